//! Routing, as pure functions every carrier shares (the embedded hub, the
//! MQTT link and observer, the virtual-time scheduler): who a message goes
//! to, and the halt rule — a `halt` from any robot stops every robot, with
//! the reason its data gives.
//!
//! Uses `net::wire` only.

use crate::net::wire::Message;

/// Whether `name` receives a message from `from` to `to`: the named
/// robot, or every robot but the sender for a broadcast (`to` `None`).
pub fn goes_to(from: &str, to: Option<&str>, name: &str) -> bool {
    match to {
        Some(t) => t == name,
        None => name != from,
    }
}

/// The names of `names` that receive a message from `from` to `to`.
pub fn receivers<'a>(
    from: &'a str,
    to: Option<&'a str>,
    names: impl IntoIterator<Item = &'a str> + 'a,
) -> impl Iterator<Item = &'a str> + 'a {
    names.into_iter().filter(move |n| goes_to(from, to, n))
}

/// Whether a message stops the whole system.
pub fn is_halt(m: &Message) -> bool {
    is_halt_kind(&m.kind)
}

/// Whether messages of this kind stop the whole system.
pub fn is_halt_kind(kind: &str) -> bool {
    kind == "halt"
}

/// The reason a halt message gives, with its sender.
pub fn halt_reason(m: &Message) -> String {
    let reason = m.data.get("reason").and_then(|r| r.as_str()).unwrap_or("halt");
    format!("{reason} (from {})", m.from)
}

/// Messages the receiver must get at least once (resent after a lost
/// connection, duplicates dropped): the task protocol and the halt rule.
/// Periodic reports (`position`, heartbeats) may be lost; the next one
/// replaces them.
pub fn must_arrive(kind: &str) -> bool {
    !is_report(kind)
}

/// Periodic reports (`position`): a broadcast one goes only to the robots
/// that read their messages (that have waited for one), as nobody else
/// would ever take it, and reports are most of the traffic of a fleet.
pub fn is_report(kind: &str) -> bool {
    kind == "position"
}

/// Whether a broadcast of `kind` goes to a robot that `reads` (has waited
/// for a message) or not.
pub fn broadcast_to(kind: &str, reads: bool) -> bool {
    reads || !is_report(kind)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn a_broadcast_goes_to_all_others_and_a_directed_message_to_one() {
        let names = ["A", "B", "C"];
        assert_eq!(receivers("A", None, names).collect::<Vec<_>>(), ["B", "C"]);
        assert_eq!(receivers("A", Some("C"), names).collect::<Vec<_>>(), ["C"]);
        assert_eq!(receivers("A", Some("A"), names).collect::<Vec<_>>(), ["A"]);
    }

    #[test]
    fn a_halt_names_its_reason_and_sender() {
        let mut m = Message {
            from: "A1".into(),
            to: None,
            kind: "halt".into(),
            data: serde_json::json!({"reason": "no go"}),
            time: 0,
        };
        assert!(is_halt(&m));
        assert_eq!(halt_reason(&m), "no go (from A1)");
        m.data = serde_json::Value::Null;
        assert_eq!(halt_reason(&m), "halt (from A1)");
    }
}
