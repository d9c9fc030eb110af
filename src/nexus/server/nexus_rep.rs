//! The nexus connection (docs/nexus.md, "Start-up"): identity, the `nHb` heartbeat with
//! the Usbor, camera and rep lists (only the lists that changed), ping.

use std::time::Duration;

use super::session::{sign_off, unexpected, Binding, Conn, Outcome};
use crate::nexus::wire::client_msg::{ClientElem, ElemInfo};
use crate::nexus::wire::server_msg::{self, ServerElem};
use crate::nexus::wire::tree::ProtoError;
use crate::nexus::{NEXUS_VERSION, RBX_XML_VERSION};
use crate::rascal::codes;

pub fn handle(c: &mut Conn, el: &ClientElem, info: &ElemInfo) -> Outcome {
    match el {
        ClientElem::IdentifyNexus => c.send(server_msg::one(ServerElem::IdentifyNexus {
            nexus_ver: NEXUS_VERSION.into(),
            rbx_xml_ver: RBX_XML_VERSION.into(),
        })),
        ClientElem::RefreshNexus => {
            let server = std::sync::Arc::clone(&c.server);
            if let Binding::Nexus(n) = &mut c.binding {
                let msg = n.nhb(&server, c.id, true);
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
            if let Binding::Nexus(n) = &mut c.binding {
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
