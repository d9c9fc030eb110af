//! Server -> client messages (Nexus -> Nexway; docs/nexus.md): typed,
//! read from a frame and written in the exact form the Nexus sends,
//! including the device heartbeats it relays (`pHb`, `sHb`, `uHb`).

use super::tree::{self, int_at, leaf_int, long_at, Elem, MsgError, ProtoError};
use super::xml::Xml;
use crate::rascal::codes;

#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum OpenKind {
    Nexus,
    Usbor,
    Camera,
}

impl OpenKind {
    pub fn tag(self) -> &'static str {
        match self {
            OpenKind::Nexus => "nexus",
            OpenKind::Usbor => "usbor",
            OpenKind::Camera => "camera",
        }
    }
}

/// `<err ern ermp ert? errMsg?/>` answering a request.
#[derive(Clone, Debug, PartialEq, Eq)]
pub struct ErrReply {
    pub ern: i64,
    pub ermp: i64,
    pub ert: Option<String>,
    pub err_msg: Option<String>,
}

/// `nHb`: only the lists that changed are present.
#[derive(Clone, Debug, PartialEq, Eq, Default)]
pub struct NHb {
    pub usbors: Option<Vec<String>>,
    pub cams: Option<Vec<String>>,
    pub reps: Option<Vec<String>>,
}

#[derive(Clone, Debug, PartialEq, Eq)]
pub struct SrvIdent {
    pub id: i64,
    pub typ: i64,
    pub port: i64,
    pub cflg: i64,
    pub rflg: i64,
    pub pmin: i64,
    pub pmax: i64,
}

#[derive(Clone, Debug, PartialEq, Eq)]
pub struct DigIdent {
    pub id: i64,
    pub typ: i64,
    pub port: i64,
    pub cflg: i64,
}

#[derive(Clone, Debug, PartialEq, Eq)]
pub struct SnsIdent {
    pub id: i64,
    pub typ: i64,
    pub port: i64,
}

#[derive(Clone, Debug, PartialEq, Eq)]
pub struct PodIdent {
    pub id: i64,
    pub name: String,
    pub servos: Vec<SrvIdent>,
    pub digouts: Vec<DigIdent>,
    pub sensors: Vec<SnsIdent>,
}

/// The `idUb` identity reply.
#[derive(Clone, Debug, PartialEq, Eq)]
pub struct Identity {
    pub name: String,
    pub serial_num: String,
    pub mver: String,
    pub cfnm: String,
    pub cfid: i64,
    pub pods: Vec<PodIdent>,
}

/// A pod's main or quick script slot.
#[derive(Clone, Debug, PartialEq, Eq)]
pub struct ScriptSlot {
    pub script_mod: i64,
    pub script_name: String,
    pub rep_name: String,
    pub seq: i64,
    pub text: String,
}

/// `podCmdStart`/`podCmdFinish`.
#[derive(Clone, Debug, PartialEq, Eq)]
pub struct CmdRef {
    pub pod_cmd_mod: Option<i64>,
    pub rep_name: String,
    pub seq: i64,
}

#[derive(Clone, Debug, PartialEq, Eq)]
pub struct Act {
    pub code: i64,
    pub descrip: String,
}

impl Act {
    pub fn idle() -> Act {
        Act {
            code: 0,
            descrip: "idle".into(),
        }
    }
    pub fn working() -> Act {
        Act {
            code: 1,
            descrip: "working".into(),
        }
    }
    pub fn stopping() -> Act {
        Act {
            code: 2,
            descrip: "stopping".into(),
        }
    }
}

/// Where in a script something is (`currCmd`, and the first six fields of
/// a script error).
#[derive(Clone, Debug, PartialEq, Eq)]
pub struct ScriptPos {
    pub quick: bool,
    pub script_mod: i64,
    pub start: i64,
    pub end: i64,
    pub line: i64,
    pub column: i64,
}

#[derive(Clone, Debug, PartialEq, Eq)]
pub struct ScriptErr {
    pub at: ScriptPos,
    pub ern: i64,
    pub ert: Option<String>,
    pub err_msg: Option<String>,
}

#[derive(Clone, Debug, PartialEq, Eq)]
pub struct WaitCount {
    pub wait_mod: i64,
    pub count: i64,
}

/// `pss`: the changed parts of a pod's scripting state, in fixed order.
#[derive(Clone, Debug, PartialEq, Eq, Default)]
pub struct Pss {
    pub pod: i64,
    pub finish: Option<CmdRef>,
    pub start: Option<CmdRef>,
    pub act: Option<Act>,
    pub main: Option<ScriptSlot>,
    pub quick: Option<ScriptSlot>,
    pub curr: Option<ScriptPos>,
    pub wait: Option<WaitCount>,
    pub err: Option<ScriptErr>,
}

#[derive(Clone, Debug, PartialEq, Eq)]
pub enum PsxKind {
    Stopped { stopper: String },
    Err(ScriptErr),
}

/// `psx`: a scripting exception, sent to the client whose command ran.
#[derive(Clone, Debug, PartialEq, Eq)]
pub struct Psx {
    pub pod: i64,
    pub kind: PsxKind,
}

/// Servo property tags of `pHb`, in their fixed order.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash)]
pub enum PropTag {
    Pos,
    Mnps,
    Mxps,
    Ntps,
    P0ps,
    Mxsp,
    Acl,
    Dcl,
    Inv,
    Pin,
    Pwr,
    Absi,
}

impl PropTag {
    pub const ALL: [PropTag; 12] = [
        PropTag::Pos,
        PropTag::Mnps,
        PropTag::Mxps,
        PropTag::Ntps,
        PropTag::P0ps,
        PropTag::Mxsp,
        PropTag::Acl,
        PropTag::Dcl,
        PropTag::Inv,
        PropTag::Pin,
        PropTag::Pwr,
        PropTag::Absi,
    ];

    pub fn tag(self) -> &'static str {
        match self {
            PropTag::Pos => "pos",
            PropTag::Mnps => "mnps",
            PropTag::Mxps => "mxps",
            PropTag::Ntps => "ntps",
            PropTag::P0ps => "p0ps",
            PropTag::Mxsp => "mxsp",
            PropTag::Acl => "acl",
            PropTag::Dcl => "dcl",
            PropTag::Inv => "inv",
            PropTag::Pin => "pin",
            PropTag::Pwr => "pwr",
            PropTag::Absi => "absi",
        }
    }

    /// The rsx property name (`prop(servo, NAME)`).
    pub fn prop_name(self) -> &'static str {
        match self {
            PropTag::Pos => "pos",
            PropTag::Mnps => "minpos",
            PropTag::Mxps => "maxpos",
            PropTag::Ntps => "initpos",
            PropTag::P0ps => "p0pos",
            PropTag::Mxsp => "maxspd",
            PropTag::Acl => "accel",
            PropTag::Dcl => "decel",
            PropTag::Inv => "invert",
            PropTag::Pin => "pinned",
            PropTag::Pwr => "power",
            PropTag::Absi => "absi",
        }
    }

    pub fn from_prop_name(name: &str) -> Option<PropTag> {
        PropTag::ALL
            .into_iter()
            .find(|t| t.prop_name().eq_ignore_ascii_case(name))
    }
}

/// `id value` pairs of a heartbeat tag (`s1 810 s2 5`).
pub type Pairs = Vec<(i64, i64)>;

/// `pHb`: property heartbeat (all parts optional).
#[derive(Clone, Debug, PartialEq, Eq, Default)]
pub struct PHb {
    pub pod: i64,
    pub props: Vec<(PropTag, Pairs)>,
    pub dig: Option<Pairs>,
    pub pse: Option<i64>,
    pub ubt: Option<i64>,
}

/// `sHb`: sensor heartbeat.
#[derive(Clone, Debug, PartialEq, Eq, Default)]
pub struct SHb {
    pub pod: i64,
    pub sns: Option<Pairs>,
    pub ubt: Option<i64>,
}

/// `uHb`: Usbor heartbeat.
#[derive(Clone, Debug, PartialEq, Eq, Default)]
pub struct UHb {
    pub phbi: Option<i64>,
    pub shbi: Option<i64>,
    pub uhbi: Option<i64>,
    pub ubt: Option<i64>,
}

#[derive(Clone, Debug, PartialEq, Eq)]
pub enum ServerElem {
    OpenAck {
        kind: OpenKind,
        rep_name: String,
    },
    Ok,
    Err(ErrReply),
    IdentifyNexus {
        nexus_ver: String,
        rbx_xml_ver: String,
    },
    NHb(NHb),
    Pong {
        time: i64,
    },
    /// The Nexus never pings, but a client answers one if it comes.
    Ping {
        time: i64,
    },
    SignOff {
        reason: Option<String>,
    },
    IdUb(Box<Identity>),
    Pss(Box<Pss>),
    Psx(Psx),
    PHb(PHb),
    SHb(SHb),
    UHb(UHb),
}

#[derive(Clone, Debug, PartialEq, Eq)]
pub struct ServerMsg {
    pub id: Option<i64>,
    pub elems: Vec<ServerElem>,
}

// ---------------------------------------------------------------- reading

/// Reads one frame from a server.
pub fn parse(frame: &str) -> Result<ServerMsg, MsgError> {
    let root = tree::parse_frame(frame)?;
    let mut id = None;
    let wrap = |id: Option<i64>| move |error: ProtoError| MsgError { id, error };
    let [a] = root.attrs_in_order(&[("id", false)]).map_err(wrap(None))?;
    if let Some(a) = a {
        id = Some(int_at(&a.value, a.end).map_err(wrap(None))?);
    }
    let mut elems = Vec::new();
    for c in root.kids().map_err(wrap(id))?.e_children() {
        elems.push(elem(c).map_err(wrap(id))?);
    }
    Ok(ServerMsg { id, elems })
}

trait AllKids<'a> {
    fn e_children(self) -> Vec<&'a Elem>;
}

impl<'a> AllKids<'a> for tree::Children<'a> {
    fn e_children(mut self) -> Vec<&'a Elem> {
        let mut v = Vec::new();
        while let Some(c) = self.next_any() {
            v.push(c);
        }
        v
    }
}

fn int_attr(e: &Elem, name: &str) -> Result<i64, ProtoError> {
    let [a] = e.required(&[name])?;
    int_at(&a.value, a.end)
}

fn leaf_str(e: &Elem) -> Result<String, ProtoError> {
    e.no_attrs()?;
    Ok(e.leaf_text()?.to_string())
}

fn childless(e: &Elem) -> Result<(), ProtoError> {
    e.kids()?.done()
}

fn pairs(e: &Elem, prefix: char) -> Result<Pairs, ProtoError> {
    e.no_attrs()?;
    let text = e.leaf_text()?;
    let words: Vec<&str> = text.split_ascii_whitespace().collect();
    if !words.len().is_multiple_of(2) {
        return Err(ProtoError::new(codes::NUMBER_INVALID, e.text_pos, text.trim()));
    }
    let mut out = Vec::with_capacity(words.len() / 2);
    for (id, v) in words.iter().step_by(2).zip(words.iter().skip(1).step_by(2)) {
        let id = id
            .strip_prefix(prefix)
            .and_then(crate::rascal::javastr::parse_int)
            .ok_or_else(|| ProtoError::new(codes::NUMBER_INVALID, e.text_pos, *id))?;
        let v = crate::rascal::javastr::parse_int(v)
            .ok_or_else(|| ProtoError::new(codes::NUMBER_INVALID, e.text_pos, *v))?;
        out.push((id, v));
    }
    Ok(out)
}

fn slot(e: &Elem) -> Result<ScriptSlot, ProtoError> {
    let [script_mod, script_name, rep_name, seq] =
        e.required(&["scriptMod", "scriptName", "repName", "seq"])?;
    Ok(ScriptSlot {
        script_mod: int_at(&script_mod.value, script_mod.end)?,
        script_name: script_name.value.clone(),
        rep_name: rep_name.value.clone(),
        seq: int_at(&seq.value, seq.end)?,
        text: e.leaf_text()?.to_string(),
    })
}

fn cmd_ref(e: &Elem, with_mod: bool) -> Result<CmdRef, ProtoError> {
    childless(e)?;
    let (m, r, s) = if with_mod {
        let [m, r, s] = e.attrs_in_order(&[("podCmdMod", false), ("repName", true), ("seq", true)])?;
        (m, r, s)
    } else {
        let [r, s] = e.attrs_in_order(&[("repName", true), ("seq", true)])?;
        (None, r, s)
    };
    let pod_cmd_mod = match m {
        Some(m) => Some(int_at(&m.value, m.end)?),
        None => None,
    };
    let (Some(r), Some(s)) = (r, s) else {
        return Err(ProtoError::new(codes::LITERAL_EXPECTED, e.pos, "repName"));
    };
    Ok(CmdRef {
        pod_cmd_mod,
        rep_name: r.value.clone(),
        seq: int_at(&s.value, s.end)?,
    })
}

const POS_ATTRS: [&str; 6] = ["quickScript", "scriptMod", "startPos", "endPos", "line", "column"];

fn script_pos(
    [quick, script_mod, start, end, line, column]: &[&tree::Attr; 6],
) -> Result<ScriptPos, ProtoError> {
    let n = |a: &tree::Attr| int_at(&a.value, a.end);
    Ok(ScriptPos {
        quick: n(quick)? != 0,
        script_mod: n(script_mod)?,
        start: n(start)?,
        end: n(end)?,
        line: n(line)?,
        column: n(column)?,
    })
}

fn script_err(e: &Elem) -> Result<ScriptErr, ProtoError> {
    childless(e)?;
    let [pos @ .., ern, ert, err_msg] = e.attrs_in_order(&[
        ("quickScript", true),
        ("scriptMod", true),
        ("startPos", true),
        ("endPos", true),
        ("line", true),
        ("column", true),
        ("ern", true),
        ("ert", false),
        ("errMsg", false),
    ])?;
    let ([Some(q), Some(m), Some(s), Some(en), Some(l), Some(c)], Some(ern)) = (pos, ern) else {
        return Err(ProtoError::new(codes::LITERAL_EXPECTED, e.pos, "ern"));
    };
    Ok(ScriptErr {
        at: script_pos(&[q, m, s, en, l, c])?,
        ern: int_at(&ern.value, ern.end)?,
        ert: ert.map(|x| x.value.clone()),
        err_msg: err_msg.map(|x| x.value.clone()),
    })
}

fn pss(e: &Elem) -> Result<Pss, ProtoError> {
    let pod = int_attr(e, "podId")?;
    let mut k = e.kids()?;
    let mut p = Pss {
        pod,
        ..Pss::default()
    };
    if let Some(c) = k.opt("podCmdFinish") {
        p.finish = Some(cmd_ref(c, true)?);
    }
    if let Some(c) = k.opt("podCmdStart") {
        p.start = Some(cmd_ref(c, false)?);
    }
    if let Some(c) = k.opt("act") {
        childless(c)?;
        let [code, descrip] = c.required(&["code", "descrip"])?;
        p.act = Some(Act {
            code: int_at(&code.value, code.end)?,
            descrip: descrip.value.clone(),
        });
    }
    if let Some(c) = k.opt("mainScript") {
        p.main = Some(slot(c)?);
    }
    if let Some(c) = k.opt("quickScript") {
        p.quick = Some(slot(c)?);
    }
    if let Some(c) = k.opt("currCmd") {
        childless(c)?;
        p.curr = Some(script_pos(&c.required(&POS_ATTRS)?)?);
    }
    if let Some(c) = k.opt("waitCount") {
        childless(c)?;
        let [wait_mod, count] = c.required(&["waitMod", "waitCount"])?;
        p.wait = Some(WaitCount {
            wait_mod: int_at(&wait_mod.value, wait_mod.end)?,
            count: int_at(&count.value, count.end)?,
        });
    }
    if let Some(c) = k.opt("err") {
        p.err = Some(script_err(c)?);
    }
    k.done()?;
    Ok(p)
}

fn identity(e: &Elem) -> Result<Identity, ProtoError> {
    e.no_attrs()?;
    let mut k = e.kids()?;
    let name = leaf_str(k.req("name")?)?;
    let serial_num = leaf_str(k.req("serialNum")?)?;
    let mver = leaf_str(k.req("mver")?)?;
    let cfnm = leaf_str(k.req("cfnm")?)?;
    let cfid = leaf_int(k.req("cfid")?)?;
    let _npod = leaf_int(k.req("npod")?)?;
    let mut pods = Vec::new();
    for p in k.many("pod") {
        let id = int_attr(p, "podId")?;
        let mut pk = p.kids()?;
        let name = leaf_str(pk.req("name")?)?;
        for n in ["nsrv", "ndig", "nsns"] {
            leaf_int(pk.req(n)?)?;
        }
        let mut pod = PodIdent {
            id,
            name,
            servos: Vec::new(),
            digouts: Vec::new(),
            sensors: Vec::new(),
        };
        for s in pk.many("srv") {
            let id = int_attr(s, "id")?;
            let mut sk = s.kids()?;
            let typ = leaf_int(sk.req("typ")?)?;
            let port = leaf_int(sk.req("port")?)?;
            let cflg = leaf_int(sk.req("cflg")?)?;
            let rflg = leaf_int(sk.req("rflg")?)?;
            let pmin = leaf_int(sk.req("pmin")?)?;
            let pmax = leaf_int(sk.req("pmax")?)?;
            sk.done()?;
            pod.servos.push(SrvIdent {
                id,
                typ,
                port,
                cflg,
                rflg,
                pmin,
                pmax,
            });
        }
        for d in pk.many("dig") {
            let id = int_attr(d, "id")?;
            let mut dk = d.kids()?;
            let typ = leaf_int(dk.req("typ")?)?;
            let port = leaf_int(dk.req("port")?)?;
            let cflg = leaf_int(dk.req("cflg")?)?;
            dk.done()?;
            pod.digouts.push(DigIdent { id, typ, port, cflg });
        }
        for s in pk.many("sns") {
            let id = int_attr(s, "id")?;
            let mut sk = s.kids()?;
            let typ = leaf_int(sk.req("typ")?)?;
            let port = leaf_int(sk.req("port")?)?;
            sk.done()?;
            pod.sensors.push(SnsIdent { id, typ, port });
        }
        pk.done()?;
        pods.push(pod);
    }
    // The device's own form also carries calibration and time.
    let _ = k.opt("clb");
    let _ = k.opt("ubt");
    k.done()?;
    Ok(Identity {
        name,
        serial_num,
        mver,
        cfnm,
        cfid,
        pods,
    })
}

fn names(list: &Elem, count: &str, item: &str) -> Result<Vec<String>, ProtoError> {
    list.no_attrs()?;
    let mut k = list.kids()?;
    leaf_int(k.req(count)?)?;
    let mut out = Vec::new();
    for c in k.many(item) {
        childless(c)?;
        let [name] = c.required(&["name"])?;
        out.push(name.value.clone());
    }
    k.done()?;
    Ok(out)
}

fn elem(e: &Elem) -> Result<ServerElem, ProtoError> {
    Ok(match e.name.as_str() {
        "OK" => {
            e.empty()?;
            ServerElem::Ok
        }
        "err" => {
            childless(e)?;
            let [ern, ermp, ert, err_msg] =
                e.attrs_in_order(&[("ern", true), ("ermp", true), ("ert", false), ("errMsg", false)])?;
            let (Some(ern), Some(ermp)) = (ern, ermp) else {
                return Err(ProtoError::new(codes::LITERAL_EXPECTED, e.pos, "ern"));
            };
            ServerElem::Err(ErrReply {
                ern: int_at(&ern.value, ern.end)?,
                ermp: int_at(&ermp.value, ermp.end)?,
                ert: ert.map(|x| x.value.clone()),
                err_msg: err_msg.map(|x| x.value.clone()),
            })
        }
        "openAck" => {
            e.no_attrs()?;
            let mut k = e.kids()?;
            let Some(c) = k.next_any() else {
                return Err(ProtoError::new(codes::LITERAL_EXPECTED, e.end, "nexus"));
            };
            k.done()?;
            childless(c)?;
            let kind = match c.name.as_str() {
                "nexus" => OpenKind::Nexus,
                "usbor" => OpenKind::Usbor,
                "camera" => OpenKind::Camera,
                _ => return Err(c.unexpected()),
            };
            let [rep_name] = c.required(&["repName"])?;
            ServerElem::OpenAck {
                kind,
                rep_name: rep_name.value.clone(),
            }
        }
        "identifyNexus" => {
            e.no_attrs()?;
            let mut k = e.kids()?;
            let nexus_ver = leaf_str(k.req("nexusVer")?)?;
            let rbx_xml_ver = leaf_str(k.req("rbxXmlVer")?)?;
            k.done()?;
            ServerElem::IdentifyNexus {
                nexus_ver,
                rbx_xml_ver,
            }
        }
        "nHb" => {
            e.no_attrs()?;
            let mut k = e.kids()?;
            let mut h = NHb::default();
            if let Some(c) = k.opt("usborList") {
                h.usbors = Some(names(c, "numUsbor", "usbor")?);
            }
            if let Some(c) = k.opt("camList") {
                h.cams = Some(names(c, "numCams", "cam")?);
            }
            if let Some(c) = k.opt("repList") {
                h.reps = Some(names(c, "numReps", "rep")?);
            }
            k.done()?;
            ServerElem::NHb(h)
        }
        "pong" | "ping" => {
            let [a] = e.required(&["time"])?;
            childless(e)?;
            let time = long_at(&a.value, a.end)?;
            if e.name == "pong" {
                ServerElem::Pong { time }
            } else {
                ServerElem::Ping { time }
            }
        }
        "signOff" => {
            childless(e)?;
            let [reason] = e.attrs_in_order(&[("reason", false)])?;
            ServerElem::SignOff {
                reason: reason.map(|x| x.value.clone()),
            }
        }
        "idUb" => ServerElem::IdUb(Box::new(identity(e)?)),
        "pss" => ServerElem::Pss(Box::new(pss(e)?)),
        "psx" => {
            let pod = int_attr(e, "podId")?;
            let mut k = e.kids()?;
            let kind = if let Some(c) = k.opt("stopped") {
                childless(c)?;
                let [stopper] = c.required(&["stopper"])?;
                PsxKind::Stopped {
                    stopper: stopper.value.clone(),
                }
            } else {
                PsxKind::Err(script_err(k.req("err")?)?)
            };
            k.done()?;
            ServerElem::Psx(Psx { pod, kind })
        }
        "pHb" => {
            let pod = int_attr(e, "podId")?;
            let mut k = e.kids()?;
            let mut h = PHb {
                pod,
                ..PHb::default()
            };
            for t in PropTag::ALL {
                if let Some(c) = k.opt(t.tag()) {
                    h.props.push((t, pairs(c, 's')?));
                }
            }
            if let Some(c) = k.opt("dig") {
                h.dig = Some(pairs(c, 'd')?);
            }
            if let Some(c) = k.opt("pse") {
                h.pse = Some(leaf_int(c)?);
            }
            if let Some(c) = k.opt("ubt") {
                h.ubt = Some(leaf_int(c)?);
            }
            k.done()?;
            ServerElem::PHb(h)
        }
        "sHb" => {
            let pod = int_attr(e, "podId")?;
            let mut k = e.kids()?;
            let mut h = SHb {
                pod,
                ..SHb::default()
            };
            if let Some(c) = k.opt("sns") {
                h.sns = Some(pairs(c, 's')?);
            }
            if let Some(c) = k.opt("ubt") {
                h.ubt = Some(leaf_int(c)?);
            }
            k.done()?;
            ServerElem::SHb(h)
        }
        "uHb" => {
            e.no_attrs()?;
            let mut k = e.kids()?;
            let mut h = UHb::default();
            let mut get = |n: &str| -> Result<Option<i64>, ProtoError> {
                match k.opt(n) {
                    Some(c) => Ok(Some(leaf_int(c)?)),
                    None => Ok(None),
                }
            };
            h.phbi = get("phbi")?;
            h.shbi = get("shbi")?;
            h.uhbi = get("uhbi")?;
            h.ubt = get("ubt")?;
            k.done()?;
            ServerElem::UHb(h)
        }
        _ => return Err(e.unexpected()),
    })
}

// ---------------------------------------------------------------- writing

fn write_pairs(x: &mut Xml, tag: &str, prefix: char, p: &Pairs) {
    let text = p
        .iter()
        .map(|(id, v)| format!("{prefix}{id} {v}"))
        .collect::<Vec<_>>()
        .join(" ");
    x.leaf(tag, text);
}

fn write_slot(x: &mut Xml, tag: &str, s: &ScriptSlot) {
    x.start(tag)
        .attr("scriptMod", s.script_mod)
        .attr("scriptName", &s.script_name)
        .attr("repName", &s.rep_name)
        .attr("seq", s.seq)
        .gt()
        .text(&s.text)
        .close(tag);
}

fn write_pos(x: &mut Xml, p: &ScriptPos) {
    x.attr("quickScript", i64::from(p.quick))
        .attr("scriptMod", p.script_mod)
        .attr("startPos", p.start)
        .attr("endPos", p.end)
        .attr("line", p.line)
        .attr("column", p.column);
}

fn write_script_err(x: &mut Xml, e: &ScriptErr) {
    x.start("err");
    write_pos(x, &e.at);
    x.attr("ern", e.ern)
        .opt_attr("ert", e.ert.as_ref())
        .opt_attr("errMsg", e.err_msg.as_ref())
        .empty();
}

fn write_names(x: &mut Xml, list: &str, count: &str, item: &str, names: &[String]) {
    x.start(list).gt().leaf(count, names.len());
    for n in names {
        x.start(item).attr("name", n).empty();
    }
    x.close(list);
}

impl ServerElem {
    /// Writes the element as the Nexus does.
    pub fn write(&self, x: &mut Xml) {
        match self {
            ServerElem::OpenAck { kind, rep_name } => {
                x.start("openAck")
                    .gt()
                    .start(kind.tag())
                    .attr("repName", rep_name)
                    .empty()
                    .close("openAck");
            }
            ServerElem::Ok => {
                x.bare("OK");
            }
            ServerElem::Err(e) => {
                x.start("err")
                    .attr("ern", e.ern)
                    .attr("ermp", e.ermp)
                    .opt_attr("ert", e.ert.as_ref())
                    .opt_attr("errMsg", e.err_msg.as_ref())
                    .empty();
            }
            ServerElem::IdentifyNexus {
                nexus_ver,
                rbx_xml_ver,
            } => {
                x.start("identifyNexus")
                    .gt()
                    .leaf("nexusVer", nexus_ver)
                    .leaf("rbxXmlVer", rbx_xml_ver)
                    .close("identifyNexus");
            }
            ServerElem::NHb(h) => {
                x.start("nHb").gt();
                if let Some(u) = &h.usbors {
                    write_names(x, "usborList", "numUsbor", "usbor", u);
                }
                if let Some(c) = &h.cams {
                    write_names(x, "camList", "numCams", "cam", c);
                }
                if let Some(r) = &h.reps {
                    write_names(x, "repList", "numReps", "rep", r);
                }
                x.close("nHb");
            }
            ServerElem::Pong { time } => {
                x.start("pong").attr("time", time).empty();
            }
            ServerElem::Ping { time } => {
                x.start("ping").attr("time", time).empty();
            }
            ServerElem::SignOff { reason } => {
                x.start("signOff").opt_attr("reason", reason.as_ref()).empty();
            }
            ServerElem::IdUb(id) => write_identity(x, id),
            ServerElem::Pss(p) => {
                x.start("pss").attr("podId", p.pod).gt();
                if let Some(f) = &p.finish {
                    x.start("podCmdFinish")
                        .opt_attr("podCmdMod", f.pod_cmd_mod)
                        .attr("repName", &f.rep_name)
                        .attr("seq", f.seq)
                        .empty();
                }
                if let Some(s) = &p.start {
                    x.start("podCmdStart")
                        .attr("repName", &s.rep_name)
                        .attr("seq", s.seq)
                        .empty();
                }
                if let Some(a) = &p.act {
                    x.start("act")
                        .attr("code", a.code)
                        .attr("descrip", &a.descrip)
                        .empty();
                }
                if let Some(m) = &p.main {
                    write_slot(x, "mainScript", m);
                }
                if let Some(q) = &p.quick {
                    write_slot(x, "quickScript", q);
                }
                if let Some(c) = &p.curr {
                    x.start("currCmd");
                    write_pos(x, c);
                    x.empty();
                }
                if let Some(w) = &p.wait {
                    x.start("waitCount")
                        .attr("waitMod", w.wait_mod)
                        .attr("waitCount", w.count)
                        .empty();
                }
                if let Some(e) = &p.err {
                    write_script_err(x, e);
                }
                x.close("pss");
            }
            ServerElem::Psx(p) => {
                x.start("psx").attr("podId", p.pod).gt();
                match &p.kind {
                    PsxKind::Stopped { stopper } => {
                        x.start("stopped").attr("stopper", stopper).empty();
                    }
                    PsxKind::Err(e) => write_script_err(x, e),
                }
                x.close("psx");
            }
            ServerElem::PHb(h) => {
                x.start("pHb").attr("podId", h.pod).gt();
                for (t, p) in &h.props {
                    write_pairs(x, t.tag(), 's', p);
                }
                if let Some(d) = &h.dig {
                    write_pairs(x, "dig", 'd', d);
                }
                if let Some(p) = h.pse {
                    x.leaf("pse", p);
                }
                if let Some(u) = h.ubt {
                    x.leaf("ubt", u);
                }
                x.close("pHb");
            }
            ServerElem::SHb(h) => {
                x.start("sHb").attr("podId", h.pod).gt();
                if let Some(s) = &h.sns {
                    write_pairs(x, "sns", 's', s);
                }
                if let Some(u) = h.ubt {
                    x.leaf("ubt", u);
                }
                x.close("sHb");
            }
            ServerElem::UHb(h) => {
                x.start("uHb").gt();
                for (n, v) in [
                    ("phbi", h.phbi),
                    ("shbi", h.shbi),
                    ("uhbi", h.uhbi),
                    ("ubt", h.ubt),
                ] {
                    if let Some(v) = v {
                        x.leaf(n, v);
                    }
                }
                x.close("uHb");
            }
        }
    }
}

fn write_identity(x: &mut Xml, id: &Identity) {
    x.start("idUb")
        .gt()
        .leaf("name", &id.name)
        .leaf("serialNum", &id.serial_num)
        .leaf("mver", &id.mver)
        .leaf("cfnm", &id.cfnm)
        .leaf("cfid", id.cfid)
        .leaf("npod", id.pods.len());
    for p in &id.pods {
        x.start("pod")
            .attr("podId", p.id)
            .gt()
            .leaf("name", &p.name)
            .leaf("nsrv", p.servos.len())
            .leaf("ndig", p.digouts.len())
            .leaf("nsns", p.sensors.len());
        for s in &p.servos {
            x.start("srv")
                .attr("id", s.id)
                .gt()
                .leaf("typ", s.typ)
                .leaf("port", s.port)
                .leaf("cflg", s.cflg)
                .leaf("rflg", s.rflg)
                .leaf("pmin", s.pmin)
                .leaf("pmax", s.pmax)
                .close("srv");
        }
        for d in &p.digouts {
            x.start("dig")
                .attr("id", d.id)
                .gt()
                .leaf("typ", d.typ)
                .leaf("port", d.port)
                .leaf("cflg", d.cflg)
                .close("dig");
        }
        for s in &p.sensors {
            x.start("sns")
                .attr("id", s.id)
                .gt()
                .leaf("typ", s.typ)
                .leaf("port", s.port)
                .close("sns");
        }
        x.close("pod");
    }
    x.close("idUb");
}

/// One whole server message.
pub fn write(id: Option<i64>, elems: &[ServerElem]) -> String {
    let mut x = Xml::msg(id);
    for e in elems {
        e.write(&mut x);
    }
    x.finish()
}

/// `<msg id="N"><OK/></msg>`.
pub fn ok(id: i64) -> String {
    write(Some(id), &[ServerElem::Ok])
}

/// `<msg id="N"><err .../></msg>`.
pub fn err(id: i64, ern: i64, ermp: i64, ert: Option<String>, err_msg: Option<String>) -> String {
    write(
        Some(id),
        &[ServerElem::Err(ErrReply {
            ern,
            ermp,
            ert,
            err_msg,
        })],
    )
}

/// An error reply built from a protocol error (`errMsg` with the token).
pub fn proto_err(id: i64, e: &ProtoError) -> String {
    // An empty token is left out of `ert` (but still ends errMsg: "... - ").
    let ert = e.token.clone().filter(|t| !t.is_empty());
    err(id, e.code, e.pos, ert, Some(e.message()))
}

/// One message holding one element.
pub fn one(e: ServerElem) -> String {
    write(None, &[e])
}

#[cfg(test)]
mod tests {
    use super::PropTag;

    #[test]
    fn property_tags_name_the_pods_properties_in_their_order() {
        let names: Vec<&str> = PropTag::ALL.iter().map(|t| t.prop_name()).collect();
        assert_eq!(names, crate::robot::pod::PROP_NAMES);
        assert_eq!(PropTag::from_prop_name("MaxSpd"), Some(PropTag::Mxsp));
    }
}
