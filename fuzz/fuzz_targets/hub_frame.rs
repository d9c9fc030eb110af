//! The hub's frame decoder: length prefixes and JSON bodies as they come
//! off a socket, frame after frame, truncated or oversized. A frame that
//! decodes must encode and decode to the same frame.
#![no_main]

use libfuzzer_sys::fuzz_target;
use rsx::net::wire;

fuzz_target!(|data: &[u8]| {
    let _ = wire::decode(data);
    let mut r = data;
    for _ in 0..64 {
        match wire::read_frame(&mut r) {
            Ok(Some(frame)) => {
                if let Ok(bytes) = wire::encode(&frame) {
                    let again = wire::read_frame(&mut &bytes[..]);
                    assert_eq!(again, Ok(Some(frame)));
                }
            }
            Ok(None) | Err(_) => break,
        }
    }
});
