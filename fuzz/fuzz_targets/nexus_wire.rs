//! The Nexus wire protocol both ways: bytes as a client sends them into
//! the server's reader, bytes as a server sends them into the client's
//! reader (split at a point the input chooses, so frames arrive in
//! pieces), and the script, firmware command and Pod GUI file parsers on
//! the text. A server message that reads must read the same after it is
//! written.
#![no_main]

use libfuzzer_sys::fuzz_target;
use rsx::nexus::wire::reader::{ClientReader, ServerReader};
use rsx::nexus::wire::{client_msg, server_msg};
use rsx::rascal::{native, script::Script};

fuzz_target!(|data: &[u8]| {
    let Some((&cut, data)) = data.split_first() else {
        return;
    };
    let cut = (cut as usize).min(data.len());
    let (a, b) = data.split_at(cut);

    let mut server_side = ClientReader::new();
    for r in server_side.feed(a).into_iter().chain(server_side.feed(b)) {
        let elems: Vec<_> = r.msg.elems.iter().map(|(e, _)| e.clone()).collect();
        let text = client_msg::write(r.msg.id, &elems);
        let _ = client_msg::parse(&text);
    }

    let mut client_side = ServerReader::new();
    for msg in client_side.feed(a).into_iter().chain(client_side.feed(b)).flatten() {
        let text = server_msg::write(msg.id, &msg.elems);
        let again = server_msg::parse(&text);
        assert_eq!(again.as_ref().ok(), Some(&msg), "written as {text}");
    }

    let text = String::from_utf8_lossy(data);
    let _ = Script::parse(&text);
    for line in text.lines().take(64) {
        let _ = native::parse(line, 6, 2);
    }
    let _ = rsx::rascal::file::read_pod_script(&text);
});
