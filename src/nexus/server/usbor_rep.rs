//! The Usbor connection (docs/nexus.md): identity, refreshes, pod
//! commands (queued on the pod's Scripter), stop, pause, power, teach
//! commands, heartbeat intervals, ping.

use std::sync::Arc;
use std::time::Duration;

use super::peer::broadcast;
use super::pod::{JobKind, PodCtl};
use super::session::{sign_off, unexpected, Conn, Outcome, Post};
use super::state::valid_interval;
use crate::nexus::wire::client_msg::{ClientElem, ElemInfo};
use crate::nexus::wire::server_msg::{self, ServerElem};
use crate::nexus::wire::tree::ProtoError;
use crate::rascal::codes;
use crate::sync::lock;

/// How long `stp` waits for the stopped command to wind up.
const STOP_WAIT: Duration = Duration::from_secs(5);

fn pod(c: &Conn, id: i64, info: &ElemInfo) -> Result<(usize, Arc<PodCtl>), Outcome> {
    let pods = &c.server.usbor.pods;
    usize::try_from(id)
        .ok()
        .and_then(|i| i.checked_sub(1))
        .and_then(|i| pods.get(i).map(|p| (i, Arc::clone(p))))
        .ok_or_else(|| {
            Outcome::Fail(ProtoError::new(
                codes::INVALID_POD,
                info.attr_end(0),
                id.to_string(),
            ))
        })
}

fn queue(c: &mut Conn, pod_id: i64, seq: i64, kind: JobKind, info: &ElemInfo) -> Outcome {
    let (i, p) = match pod(c, pod_id, info) {
        Ok(p) => p,
        Err(o) => return o,
    };
    match p.queue(&c.peer, seq, kind) {
        Ok(()) => {
            c.post.push(Post::Wake(i));
            Outcome::Done
        }
        Err(code) => Outcome::Fail(ProtoError {
            code,
            pos: info.end as i64,
            token: None,
        }),
    }
}

pub async fn handle(c: &mut Conn, el: &ClientElem, info: &ElemInfo) -> Outcome {
    match el {
        ClientElem::IdUb => c.send(server_msg::one(ServerElem::IdUb(Box::new(
            c.server.usbor.identity.clone(),
        )))),
        ClientElem::RfUb => c.post.push(Post::UsborHeartbeat),
        ClientElem::RfPd { pod: id } => {
            let (i, p) = match pod(c, *id, info) {
                Ok(p) => p,
                Err(o) => return o,
            };
            broadcast(&c.server.usbor.clients, &p.full_pss());
            c.post.push(Post::FullHeartbeats(i));
        }
        ClientElem::SetPhbIntvl { value } | ClientElem::SetShbIntvl { value } => {
            if !valid_interval(*value) {
                return Outcome::Fail(ProtoError {
                    code: codes::OUT_OF_RANGE,
                    pos: -1,
                    token: Some(value.to_string()),
                });
            }
            let mut iv = lock(&c.server.usbor.intervals);
            if matches!(el, ClientElem::SetPhbIntvl { .. }) {
                iv.phbi = *value;
            } else {
                iv.shbi = *value;
            }
            drop(iv);
            c.post.push(Post::UsborHeartbeat);
        }
        ClientElem::RunQuickScript(s) => {
            let kind = JobKind::Quick {
                name: s.script_name.clone(),
                text: s.text.clone(),
            };
            return queue(c, s.pod, s.seq, kind, info);
        }
        ClientElem::AssignMainScript(s) => {
            let kind = JobKind::Assign {
                name: s.script_name.clone(),
                text: s.text.clone(),
            };
            return queue(c, s.pod, s.seq, kind, info);
        }
        ClientElem::RunMainLines {
            pod,
            seq,
            start_line,
            end_line,
        } => {
            let kind = JobKind::Lines {
                start: *start_line,
                end: *end_line,
            };
            return queue(c, *pod, *seq, kind, info);
        }
        ClientElem::RunMainMacro {
            pod,
            seq,
            macro_name,
            macro_iter,
        } => {
            let kind = JobKind::Macro {
                name: macro_name.clone(),
                iters: *macro_iter,
            };
            return queue(c, *pod, *seq, kind, info);
        }
        ClientElem::Stp { pod: id } => {
            let (_, p) = match pod(c, *id, info) {
                Ok(p) => p,
                Err(o) => return o,
            };
            if let Some(done) = p.stop(&c.peer.rep) {
                let _ = tokio::time::timeout(STOP_WAIT, done).await;
            }
        }
        ClientElem::RunTeachCmd { pod: id, text } => {
            let (_, p) = match pod(c, *id, info) {
                Ok(p) => p,
                Err(o) => return o,
            };
            if let Some(done) = p.stop(&c.peer.rep) {
                let _ = tokio::time::timeout(STOP_WAIT, done).await;
            }
            if let Err(e) = p.immediate(text) {
                if c.server.cfg.log_events {
                    eprintln!(
                        "rsx nexus: pod {id}: teach command `{text}` refused: {}",
                        codes::text(e.code)
                    );
                }
            }
        }
        ClientElem::Pse { pod: id } | ClientElem::Upse { pod: id } => {
            let (_, p) = match pod(c, *id, info) {
                Ok(p) => p,
                Err(o) => return o,
            };
            if matches!(el, ClientElem::Pse { .. }) {
                p.pause();
            } else {
                p.unpause();
            }
        }
        ClientElem::PwrServos { pod: id, value } => {
            let (_, p) = match pod(c, *id, info) {
                Ok(p) => p,
                Err(o) => return o,
            };
            if value != "on" && value != "off" {
                return Outcome::Fail(ProtoError::new(
                    codes::STATE_EXPECTED,
                    info.attr_end(1),
                    value.clone(),
                ));
            }
            let _ = p.immediate(&format!("power all {value}"));
        }
        ClientElem::AckFlush { pod: id } => {
            let (_, p) = match pod(c, *id, info) {
                Ok(p) => p,
                Err(o) => return o,
            };
            p.ack_flush(c.id);
        }
        ClientElem::Ping { time } => c.send(server_msg::one(ServerElem::Pong { time: *time })),
        ClientElem::Pong { .. } => {}
        ClientElem::SignOff { reason, .. } => return sign_off(c, reason),
        _ => return unexpected(el, info),
    }
    Outcome::Done
}

/// Deferred work after a reply.
pub fn post(c: &Conn, p: Post) {
    match p {
        Post::Wake(i) => {
            if let Some(p) = c.server.usbor.pods.get(i) {
                p.wake();
            }
        }
        Post::FullHeartbeats(i) => {
            if let Some(p) = c.server.usbor.pods.get(i) {
                let (ph, sh) = p.full_heartbeats();
                broadcast(&c.server.usbor.clients, &ph);
                broadcast(&c.server.usbor.clients, &sh);
            }
        }
        Post::UsborHeartbeat => broadcast(&c.server.usbor.clients, &c.server.uhb()),
    }
}
