//! Client -> server messages (Nexway -> Nexus; docs/nexus.md): typed,
//! read from a frame and written in the exact form the Nexway sends.

use super::tree::{self, int_at, long_at, Attr, Elem, ProtoError};
use super::xml::Xml;

/// What an `<open>` asks for.
#[derive(Clone, Debug, PartialEq, Eq)]
pub enum OpenReq {
    Nexus { my_name: String },
    Usbor { my_name: String, usbor_name: String },
    Camera { my_name: String, cam_name: String },
}

/// A script sent with `runQuickScript` or `assignMainScript`.
#[derive(Clone, Debug, PartialEq, Eq)]
pub struct ScriptReq {
    pub pod: i64,
    pub seq: i64,
    pub script_name: String,
    pub text: String,
}

#[derive(Clone, Debug, PartialEq, Eq)]
pub enum ClientElem {
    Open(OpenReq),
    IdentifyNexus,
    RefreshNexus,
    SetNhbIntvl {
        value: i64,
    },
    Ping {
        time: i64,
    },
    Pong {
        time: i64,
    },
    SignOff {
        reason: Option<String>,
        reason_ex: Option<String>,
    },
    RunQuickScript(ScriptReq),
    AssignMainScript(ScriptReq),
    RunMainLines {
        pod: i64,
        seq: i64,
        start_line: i64,
        end_line: i64,
    },
    RunMainMacro {
        pod: i64,
        seq: i64,
        macro_name: String,
        macro_iter: i64,
    },
    RunTeachCmd {
        pod: i64,
        text: String,
    },
    Stp {
        pod: i64,
    },
    Pse {
        pod: i64,
    },
    Upse {
        pod: i64,
    },
    PwrServos {
        pod: i64,
        value: String,
    },
    AckFlush {
        pod: i64,
    },
    SetPhbIntvl {
        value: i64,
    },
    SetShbIntvl {
        value: i64,
    },
    RfPd {
        pod: i64,
    },
    RfUb,
    IdUb,
}

/// Where an element stood in its frame (for `ermp`).
#[derive(Clone, Debug, PartialEq, Eq, Default)]
pub struct ElemInfo {
    /// Position of the element name.
    pub pos: usize,
    /// Position of the element's last `>`.
    pub end: usize,
    /// Position of each attribute's closing quote, in order.
    pub attr_ends: Vec<usize>,
}

impl ElemInfo {
    /// The closing quote of attribute `i` (the element end if absent).
    pub fn attr_end(&self, i: usize) -> usize {
        self.attr_ends.get(i).copied().unwrap_or(self.end)
    }
}

/// One frame from a client, read as far as it goes: elements are taken in
/// order until the first error.
#[derive(Clone, Debug, PartialEq, Eq)]
pub struct Incoming {
    pub id: Option<i64>,
    pub elems: Vec<(ClientElem, ElemInfo)>,
    pub error: Option<ProtoError>,
}

/// Reads one frame from a client.
pub fn parse(frame: &str) -> Incoming {
    let root = match tree::parse_frame(frame) {
        Ok(r) => r,
        Err(e) => {
            return Incoming {
                id: e.id,
                elems: Vec::new(),
                error: Some(e.error),
            }
        }
    };
    let mut inc = Incoming {
        id: None,
        elems: Vec::new(),
        error: None,
    };
    match root.attrs_in_order(&[("id", false)]) {
        Ok([a]) => {
            if let Some(a) = a {
                match int_at(&a.value, a.end) {
                    Ok(id) => inc.id = Some(id),
                    Err(e) => {
                        inc.error = Some(e);
                        return inc;
                    }
                }
            }
        }
        Err(e) => {
            inc.error = Some(e);
            return inc;
        }
    }
    if let Err(e) = root.no_text() {
        inc.error = Some(e);
        return inc;
    }
    for child in &root.children {
        match elem(child) {
            Ok(el) => inc.elems.push((
                el,
                ElemInfo {
                    pos: child.pos,
                    end: child.end,
                    attr_ends: child.attrs.iter().map(|a| a.end).collect(),
                },
            )),
            Err(e) => {
                inc.error = Some(e);
                break;
            }
        }
    }
    inc
}

/// An integer attribute; a malformed one is 101 at the value.
fn int(a: &Attr) -> Result<i64, ProtoError> {
    int_at(&a.value, a.value_pos)
}

fn childless(e: &Elem) -> Result<(), ProtoError> {
    e.no_text()?;
    match e.children.first() {
        Some(c) => Err(c.unexpected()),
        None => Ok(()),
    }
}

/// Required attributes (read first, as the start tag comes first), then
/// no content.
fn attrs_only<'e, const N: usize>(e: &'e Elem, names: &[&str; N]) -> Result<[&'e Attr; N], ProtoError> {
    let a = e.required(names)?;
    childless(e)?;
    Ok(a)
}

fn pod_only(e: &Elem) -> Result<i64, ProtoError> {
    let [pod] = attrs_only(e, &["podId"])?;
    int(pod)
}

fn value_only(e: &Elem) -> Result<i64, ProtoError> {
    let [value] = attrs_only(e, &["value"])?;
    int(value)
}

fn script(e: &Elem) -> Result<ScriptReq, ProtoError> {
    let [pod, seq, script_name] = e.required(&["podId", "seq", "scriptName"])?;
    Ok(ScriptReq {
        pod: int(pod)?,
        seq: int(seq)?,
        script_name: script_name.value.clone(),
        text: e.leaf_text()?.to_string(),
    })
}

fn elem(e: &Elem) -> Result<ClientElem, ProtoError> {
    Ok(match e.name.as_str() {
        "open" => {
            e.no_attrs()?;
            let mut k = e.kids()?;
            let Some(c) = k.next_any() else {
                return Err(ProtoError::new(
                    crate::rascal::codes::LITERAL_EXPECTED,
                    e.end,
                    "nexus",
                ));
            };
            k.done()?;
            let req = match c.name.as_str() {
                "nexus" => {
                    let [my_name] = attrs_only(c, &["myName"])?;
                    OpenReq::Nexus {
                        my_name: my_name.value.clone(),
                    }
                }
                "usbor" => {
                    let [my_name, usbor_name] = attrs_only(c, &["myName", "usborName"])?;
                    OpenReq::Usbor {
                        my_name: my_name.value.clone(),
                        usbor_name: usbor_name.value.clone(),
                    }
                }
                "camera" => {
                    let [my_name, cam_name] = attrs_only(c, &["myName", "camName"])?;
                    OpenReq::Camera {
                        my_name: my_name.value.clone(),
                        cam_name: cam_name.value.clone(),
                    }
                }
                _ => return Err(c.unexpected()),
            };
            ClientElem::Open(req)
        }
        "identifyNexus" => {
            e.empty()?;
            ClientElem::IdentifyNexus
        }
        "refreshNexus" => {
            e.empty()?;
            ClientElem::RefreshNexus
        }
        "rfUb" => {
            e.empty()?;
            ClientElem::RfUb
        }
        "idUb" => {
            e.empty()?;
            ClientElem::IdUb
        }
        "setNhbIntvl" => ClientElem::SetNhbIntvl {
            value: value_only(e)?,
        },
        "setPhbIntvl" => ClientElem::SetPhbIntvl {
            value: value_only(e)?,
        },
        "setShbIntvl" => ClientElem::SetShbIntvl {
            value: value_only(e)?,
        },
        "ping" | "pong" => {
            let [a] = attrs_only(e, &["time"])?;
            let time = long_at(&a.value, a.value_pos)?;
            if e.name == "ping" {
                ClientElem::Ping { time }
            } else {
                ClientElem::Pong { time }
            }
        }
        "signOff" => {
            let [reason, reason_ex] = e.attrs_in_order(&[("reason", false), ("reasonEx", false)])?;
            childless(e)?;
            ClientElem::SignOff {
                reason: reason.map(|a| a.value.clone()),
                reason_ex: reason_ex.map(|a| a.value.clone()),
            }
        }
        "runQuickScript" => ClientElem::RunQuickScript(script(e)?),
        "assignMainScript" => ClientElem::AssignMainScript(script(e)?),
        "runMainLines" => {
            let [pod, seq, start_line, end_line] = attrs_only(e, &["podId", "seq", "startLine", "endLine"])?;
            ClientElem::RunMainLines {
                pod: int(pod)?,
                seq: int(seq)?,
                start_line: int(start_line)?,
                end_line: int(end_line)?,
            }
        }
        "runMainMacro" => {
            let [pod, seq, macro_name, macro_iter] =
                attrs_only(e, &["podId", "seq", "macroName", "macroIter"])?;
            ClientElem::RunMainMacro {
                pod: int(pod)?,
                seq: int(seq)?,
                macro_name: macro_name.value.clone(),
                macro_iter: int(macro_iter)?,
            }
        }
        "runTeachCmd" => {
            let [pod] = e.required(&["podId"])?;
            let pod = int(pod)?;
            ClientElem::RunTeachCmd {
                pod,
                text: e.leaf_text()?.to_string(),
            }
        }
        "stp" => ClientElem::Stp { pod: pod_only(e)? },
        "pse" => ClientElem::Pse { pod: pod_only(e)? },
        "upse" => ClientElem::Upse { pod: pod_only(e)? },
        "ackFlush" => ClientElem::AckFlush { pod: pod_only(e)? },
        "rfPd" => ClientElem::RfPd { pod: pod_only(e)? },
        "pwrServos" => {
            let [pod, value] = attrs_only(e, &["podId", "value"])?;
            ClientElem::PwrServos {
                pod: int(pod)?,
                value: value.value.clone(),
            }
        }
        _ => return Err(e.unexpected()),
    })
}

fn pod_elem(x: &mut Xml, name: &str, pod: i64) {
    x.start(name).attr("podId", pod).empty();
}

fn script_elem(x: &mut Xml, name: &str, s: &ScriptReq) {
    x.start(name)
        .attr("podId", s.pod)
        .attr("seq", s.seq)
        .attr("scriptName", &s.script_name)
        .gt()
        .text(&s.text)
        .close(name);
}

impl ClientElem {
    /// Writes the element as the Nexway does.
    pub fn write(&self, x: &mut Xml) {
        match self {
            ClientElem::Open(req) => {
                x.start("open").gt();
                match req {
                    OpenReq::Nexus { my_name } => x.start("nexus").attr("myName", my_name).empty(),
                    OpenReq::Usbor { my_name, usbor_name } => x
                        .start("usbor")
                        .attr("myName", my_name)
                        .attr("usborName", usbor_name)
                        .empty(),
                    OpenReq::Camera { my_name, cam_name } => x
                        .start("camera")
                        .attr("myName", my_name)
                        .attr("camName", cam_name)
                        .empty(),
                };
                x.close("open");
            }
            ClientElem::IdentifyNexus => {
                x.bare("identifyNexus");
            }
            ClientElem::RefreshNexus => {
                x.bare("refreshNexus");
            }
            ClientElem::RfUb => {
                x.bare("rfUb");
            }
            ClientElem::IdUb => {
                x.bare("idUb");
            }
            ClientElem::SetNhbIntvl { value } => {
                x.start("setNhbIntvl").attr("value", value).empty();
            }
            ClientElem::SetPhbIntvl { value } => {
                x.start("setPhbIntvl").attr("value", value).empty();
            }
            ClientElem::SetShbIntvl { value } => {
                x.start("setShbIntvl").attr("value", value).empty();
            }
            ClientElem::Ping { time } => {
                x.start("ping").attr("time", time).empty();
            }
            ClientElem::Pong { time } => {
                x.start("pong").attr("time", time).empty();
            }
            ClientElem::SignOff { reason, reason_ex } => {
                x.start("signOff")
                    .opt_attr("reason", reason.as_ref())
                    .opt_attr("reasonEx", reason_ex.as_ref())
                    .empty();
            }
            ClientElem::RunQuickScript(s) => script_elem(x, "runQuickScript", s),
            ClientElem::AssignMainScript(s) => script_elem(x, "assignMainScript", s),
            ClientElem::RunMainLines {
                pod,
                seq,
                start_line,
                end_line,
            } => {
                x.start("runMainLines")
                    .attr("podId", pod)
                    .attr("seq", seq)
                    .attr("startLine", start_line)
                    .attr("endLine", end_line)
                    .empty();
            }
            ClientElem::RunMainMacro {
                pod,
                seq,
                macro_name,
                macro_iter,
            } => {
                x.start("runMainMacro")
                    .attr("podId", pod)
                    .attr("seq", seq)
                    .attr("macroName", macro_name)
                    .attr("macroIter", macro_iter)
                    .empty();
            }
            ClientElem::RunTeachCmd { pod, text } => {
                x.start("runTeachCmd")
                    .attr("podId", pod)
                    .gt()
                    .text(text)
                    .close("runTeachCmd");
            }
            ClientElem::Stp { pod } => pod_elem(x, "stp", *pod),
            ClientElem::Pse { pod } => pod_elem(x, "pse", *pod),
            ClientElem::Upse { pod } => pod_elem(x, "upse", *pod),
            ClientElem::AckFlush { pod } => pod_elem(x, "ackFlush", *pod),
            ClientElem::RfPd { pod } => pod_elem(x, "rfPd", *pod),
            ClientElem::PwrServos { pod, value } => {
                x.start("pwrServos")
                    .attr("podId", pod)
                    .attr("value", value)
                    .empty();
            }
        }
    }

    /// The element name on the wire.
    pub fn name(&self) -> &'static str {
        match self {
            ClientElem::Open(_) => "open",
            ClientElem::IdentifyNexus => "identifyNexus",
            ClientElem::RefreshNexus => "refreshNexus",
            ClientElem::SetNhbIntvl { .. } => "setNhbIntvl",
            ClientElem::Ping { .. } => "ping",
            ClientElem::Pong { .. } => "pong",
            ClientElem::SignOff { .. } => "signOff",
            ClientElem::RunQuickScript(_) => "runQuickScript",
            ClientElem::AssignMainScript(_) => "assignMainScript",
            ClientElem::RunMainLines { .. } => "runMainLines",
            ClientElem::RunMainMacro { .. } => "runMainMacro",
            ClientElem::RunTeachCmd { .. } => "runTeachCmd",
            ClientElem::Stp { .. } => "stp",
            ClientElem::Pse { .. } => "pse",
            ClientElem::Upse { .. } => "upse",
            ClientElem::PwrServos { .. } => "pwrServos",
            ClientElem::AckFlush { .. } => "ackFlush",
            ClientElem::SetPhbIntvl { .. } => "setPhbIntvl",
            ClientElem::SetShbIntvl { .. } => "setShbIntvl",
            ClientElem::RfPd { .. } => "rfPd",
            ClientElem::RfUb => "rfUb",
            ClientElem::IdUb => "idUb",
        }
    }

    /// The pod id of a pod-addressed element.
    pub fn pod(&self) -> Option<i64> {
        match self {
            ClientElem::RunQuickScript(s) | ClientElem::AssignMainScript(s) => Some(s.pod),
            ClientElem::RunMainLines { pod, .. }
            | ClientElem::RunMainMacro { pod, .. }
            | ClientElem::RunTeachCmd { pod, .. }
            | ClientElem::Stp { pod }
            | ClientElem::Pse { pod }
            | ClientElem::Upse { pod }
            | ClientElem::PwrServos { pod, .. }
            | ClientElem::AckFlush { pod }
            | ClientElem::RfPd { pod } => Some(*pod),
            _ => None,
        }
    }
}

/// One whole client message.
pub fn write(id: Option<i64>, elems: &[ClientElem]) -> String {
    let mut x = Xml::msg(id);
    for e in elems {
        e.write(&mut x);
    }
    x.finish()
}

#[cfg(test)]
mod tests {
    use super::*;

    fn all() -> Vec<ClientElem> {
        let sr = |pod, seq| ScriptReq {
            pod,
            seq,
            script_name: "n&\"x".into(),
            text: "macro a\nmove 1 to 5 < > & \"\nend".into(),
        };
        vec![
            ClientElem::Open(OpenReq::Nexus { my_name: "m".into() }),
            ClientElem::Open(OpenReq::Usbor {
                my_name: "a&b \"q\" <c>".into(),
                usbor_name: "SIM00000001".into(),
            }),
            ClientElem::Open(OpenReq::Camera {
                my_name: "m".into(),
                cam_name: "c".into(),
            }),
            ClientElem::IdentifyNexus,
            ClientElem::RefreshNexus,
            ClientElem::SetNhbIntvl { value: 100 },
            ClientElem::Ping { time: 1797149166195 },
            ClientElem::Pong { time: -5 },
            ClientElem::SignOff {
                reason: Some("bye".into()),
                reason_ex: None,
            },
            ClientElem::SignOff {
                reason: None,
                reason_ex: Some("x".into()),
            },
            ClientElem::RunQuickScript(sr(1, 2)),
            ClientElem::AssignMainScript(sr(2, 3)),
            ClientElem::RunMainLines {
                pod: 1,
                seq: 4,
                start_line: -1,
                end_line: 3,
            },
            ClientElem::RunMainMacro {
                pod: 1,
                seq: 5,
                macro_name: "React".into(),
                macro_iter: 0,
            },
            ClientElem::RunTeachCmd {
                pod: 1,
                text: "jump 1 by 10,3 by -10".into(),
            },
            ClientElem::Stp { pod: 1 },
            ClientElem::Pse { pod: 1 },
            ClientElem::Upse { pod: 1 },
            ClientElem::PwrServos {
                pod: 1,
                value: "off".into(),
            },
            ClientElem::AckFlush { pod: 1 },
            ClientElem::SetPhbIntvl { value: 30 },
            ClientElem::SetShbIntvl { value: 255 },
            ClientElem::RfPd { pod: 4 },
            ClientElem::RfUb,
            ClientElem::IdUb,
        ]
    }

    #[test]
    fn round_trip() {
        let elems = all();
        let wire = write(Some(7), &elems);
        let inc = parse(&wire);
        assert_eq!(inc.error, None);
        assert_eq!(inc.id, Some(7));
        let back: Vec<ClientElem> = inc.elems.into_iter().map(|(e, _)| e).collect();
        assert_eq!(back, elems);
    }

    #[test]
    fn exact_forms() {
        assert_eq!(
            write(Some(8), &[ClientElem::RunQuickScript(ScriptReq {
                pod: 1,
                seq: 1,
                script_name: "valid_move_wait.txt".into(),
                text: "move 1,2 to 500; wait 10".into(),
            })]),
            "<msg id=\"8\"><runQuickScript podId=\"1\" seq=\"1\" scriptName=\"valid_move_wait.txt\">move 1,2 to 500; wait 10</runQuickScript></msg>"
        );
        assert_eq!(
            write(
                None,
                &[ClientElem::SignOff {
                    reason: Some("External shut down.".into()),
                    reason_ex: None
                }]
            ),
            "<msg><signOff reason=\"External shut down.\"/></msg>"
        );
    }

    #[test]
    fn order_and_errors() {
        let inc = parse("<msg id=\"5\"><bogus/></msg>");
        assert_eq!(inc.error, Some(ProtoError::new(124, 13, "bogus")));
        let inc = parse("<msg id=\"3\"><rfPd seq=\"1\" podId=\"1\"/></msg>");
        assert_eq!(inc.error.map(|e| e.code), Some(500));
        let inc = parse("<msg id=\"3\"><setPhbIntvl>30</setPhbIntvl></msg>");
        let e = inc.error.unwrap();
        assert_eq!((e.code, e.token.as_deref()), (500, Some("value")));
        let inc = parse("<msg id=\"9\"><ping time=\"5\"/><ping time=\"6\"/><nope/></msg>");
        assert_eq!(inc.elems.len(), 2);
        assert_eq!(inc.error.map(|e| e.code), Some(124));
        let inc = parse("<msg id=\"9\"><rfPd podId=\"x\"/></msg>");
        assert_eq!(inc.error.map(|e| e.code), Some(101));
    }
}
