//! The nexus connection (docs/nexus.md, "Start-up"): identity, the `nHb` heartbeat with
//! the Usbor, camera and rep lists (only the lists that changed), ping.

use std::time::Duration;

use super::conn::{sign_off, unexpected, Conn, Outcome};
use crate::nexus::wire::client_msg::{ClientElem, ElemInfo};
use crate::nexus::wire::server_msg::{self, NHb, ServerElem};
use crate::nexus::wire::tree::ProtoError;
use crate::nexus::{NEXUS_VERSION, RBX_XML_VERSION};
use crate::rascal::codes;

use super::hub::Hub;

pub struct NexusConn {
    pub period: Duration,
    pub next_nhb: tokio::time::Instant,
    /// Modification counters of the lists last sent (0 = never).
    seen_usbors: i64,
    seen_cams: i64,
    seen_reps: i64,
}

/// The camera list never changes in this server; the Usbor list changes
/// once, when the Usbor appears ([`Hub::usbor_listed`]).
const LIST_MOD: i64 = 1;

impl NexusConn {
    pub fn new() -> NexusConn {
        let period = Duration::from_secs(1);
        NexusConn {
            period,
            next_nhb: tokio::time::Instant::now() + period,
            seen_usbors: 0,
            seen_cams: 0,
            seen_reps: 0,
        }
    }

    /// The next `nHb`: everything when `full`, else what changed.
    pub fn nhb(&mut self, hub: &Hub, conn: u64, full: bool) -> String {
        let (rep_mod, reps) = hub.reps(conn);
        let mut h = NHb::default();
        let (usbor_mod, usbors) = if hub.usbor_listed() {
            (LIST_MOD + 1, vec![hub.usbor.serial.clone()])
        } else {
            (LIST_MOD, Vec::new())
        };
        if full || self.seen_usbors != usbor_mod {
            h.usbors = Some(usbors);
        }
        if full || self.seen_cams != LIST_MOD {
            h.cams = Some(Vec::new());
        }
        if full || self.seen_reps != rep_mod {
            h.reps = Some(reps);
        }
        self.seen_usbors = usbor_mod;
        self.seen_cams = LIST_MOD;
        self.seen_reps = rep_mod;
        server_msg::one(ServerElem::NHb(h))
    }
}

pub fn handle(c: &mut Conn, el: &ClientElem, info: &ElemInfo) -> Outcome {
    match el {
        ClientElem::IdentifyNexus => c.send(server_msg::one(ServerElem::IdentifyNexus {
            nexus_ver: NEXUS_VERSION.into(),
            rbx_xml_ver: RBX_XML_VERSION.into(),
        })),
        ClientElem::RefreshNexus => {
            let hub = std::sync::Arc::clone(&c.hub);
            if let super::conn::Binding::Nexus(n) = &mut c.binding {
                let msg = n.nhb(&hub, c.id, true);
                c.send(msg);
            }
        }
        ClientElem::SetNhbIntvl { value } => {
            if *value < 100 {
                return Outcome::Fail(ProtoError {
                    code: codes::NUMBER_INVALID,
                    pos: -1,
                    token: Some(value.to_string()),
                });
            }
            if let super::conn::Binding::Nexus(n) = &mut c.binding {
                n.period = Duration::from_millis((*value as u64).saturating_mul(10).min(86_400_000));
                n.next_nhb = tokio::time::Instant::now() + n.period;
            }
        }
        ClientElem::Ping { time } => c.send(server_msg::one(ServerElem::Pong { time: *time })),
        ClientElem::Pong { .. } => {}
        ClientElem::SignOff { reason, .. } => return sign_off(c, reason),
        _ => return unexpected(el, info),
    }
    Outcome::Done
}
