//! The hub's `error` frame carries a typed code ([`Fault`]), and a robot's
//! link acts on the code, never on the reason's text: through a real
//! in-process hub, and against a scripted hub of the older kind, which
//! sent no code.

use std::io::Write;
use std::net::{TcpListener, TcpStream};
use std::time::{Duration, Instant};

use rsx::net::client::TcpLink;
use rsx::net::hub::{HubConfig, HubHandle};
use rsx::net::link::{LastError, Link};
use rsx::net::wire::{self, Fault, Frame};
use rsx::net::HaltSignal;

fn raw_frame(body: &str) -> Vec<u8> {
    let mut out = (body.len() as u32).to_be_bytes().to_vec();
    out.extend_from_slice(body.as_bytes());
    out
}

fn send(s: &mut TcpStream, f: &Frame) {
    s.write_all(&wire::encode(f).expect("a frame encodes"))
        .expect("the frame is written");
}

fn hello(name: &str) -> Frame {
    Frame::Hello {
        name: name.into(),
        token: None,
        resume: None,
        reports: None,
    }
}

/// The code of the first error frame `s` reads within a few seconds (other
/// frames skipped), or what ended the reading.
fn error_code(s: &mut TcpStream) -> Result<Fault, String> {
    let _ = s.set_read_timeout(Some(Duration::from_secs(5)));
    loop {
        match wire::read_frame(s) {
            Ok(Some(Frame::Error { code, .. })) => return Ok(code),
            Ok(Some(_)) => {}
            other => return Err(format!("no error frame: {other:?}")),
        }
    }
}

/// Waits up to `limit` for `cond`.
fn within(limit: Duration, mut cond: impl FnMut() -> bool) -> bool {
    let end = Instant::now() + limit;
    while Instant::now() < end {
        if cond() {
            return true;
        }
        std::thread::sleep(Duration::from_millis(20));
    }
    false
}

#[test]
fn the_hub_says_why_it_hangs_up_by_a_code() {
    let h = HubHandle::start(
        "127.0.0.1:0",
        HubConfig {
            hello_timeout: Duration::from_millis(500),
            silence: Duration::from_millis(600),
            ..HubConfig::default()
        },
    )
    .expect("hub starts");
    // Not a frame instead of a hello.
    let mut garbage = TcpStream::connect(h.addr).unwrap();
    garbage.write_all(&raw_frame("{x!!!")).unwrap();
    assert_eq!(error_code(&mut garbage), Ok(Fault::BadFrame));
    // A frame, but not a hello; and nothing at all.
    let mut early = TcpStream::connect(h.addr).unwrap();
    send(&mut early, &Frame::Heartbeat);
    assert_eq!(error_code(&mut early), Ok(Fault::NoHello));
    let mut mute = TcpStream::connect(h.addr).unwrap();
    assert_eq!(error_code(&mut mute), Ok(Fault::NoHello));
    // Registered, then a frame only a hub sends.
    let mut odd = TcpStream::connect(h.addr).unwrap();
    send(&mut odd, &hello("odd"));
    send(
        &mut odd,
        &Frame::Welcome {
            name: "odd".into(),
            robots: Vec::new(),
            declared: Vec::new(),
        },
    );
    assert_eq!(error_code(&mut odd), Ok(Fault::Unexpected));
    // Registered, then an oversized frame.
    let mut big = TcpStream::connect(h.addr).unwrap();
    send(&mut big, &hello("big"));
    big.write_all(&10_000_000u32.to_be_bytes()).unwrap();
    assert_eq!(error_code(&mut big), Ok(Fault::BadFrame));
    // Registered, then silent past the hub's limit.
    let mut quiet = TcpStream::connect(h.addr).unwrap();
    send(&mut quiet, &hello("quiet"));
    assert_eq!(error_code(&mut quiet), Ok(Fault::Silent));
}

/// A link whose hub drops it with a code ends that connection at once,
/// and records the hub's word as the reason it was lost. (Were the code
/// not read, the reason would be kept as a passing error and the lost
/// connection put down to the hub closing it.)
#[test]
fn a_link_ends_its_connection_on_a_coded_error_from_a_real_hub() {
    // Shorter than the link's heartbeat period: the hub finds it silent.
    let h = HubHandle::start(
        "127.0.0.1:0",
        HubConfig {
            silence: Duration::from_millis(300),
            ..HubConfig::default()
        },
    )
    .expect("hub starts");
    let a = TcpLink::connect(&h.addr.to_string(), "A", None, HaltSignal::default()).expect("A connects");
    let mut last = None;
    let said = within(Duration::from_secs(10), || {
        last = a.last_error();
        matches!(&last, Some(LastError::Lost(why)) if why.starts_with("the hub said: silent"))
    });
    assert!(
        said,
        "the link never put its lost connection down to the hub's word: {last:?}"
    );
}

/// A scripted hub: welcomes one robot, then hands the connection to `then`.
fn scripted_hub(then: impl FnOnce(TcpStream) + Send + 'static) -> (String, TcpListener) {
    let listener = TcpListener::bind("127.0.0.1:0").expect("listen");
    let addr = listener.local_addr().expect("an address").to_string();
    let accepting = listener.try_clone().expect("clone the listener");
    std::thread::spawn(move || {
        let Ok((mut s, _)) = accepting.accept() else {
            return;
        };
        let _ = s.set_read_timeout(Some(Duration::from_secs(5)));
        let Ok(Some(Frame::Hello { name, .. })) = wire::read_frame(&mut s) else {
            return;
        };
        send(
            &mut s,
            &Frame::Welcome {
                name,
                robots: Vec::new(),
                declared: Vec::new(),
            },
        );
        then(s);
    });
    // The listener stays open and accepts no more: a reconnection waits
    // (seconds) for an answer instead of failing at once and overwriting
    // the last error.
    (addr, listener)
}

/// An older hub said "no robot named …" in an error frame with no code,
/// and kept the connection: the link keeps it too. The same words with a
/// code that ends the connection end it: the code decides, not the text.
#[test]
fn an_uncoded_error_keeps_the_connection_and_a_coded_one_ends_it() {
    let words = "no robot named Z is connected";
    let (go, went) = std::sync::mpsc::channel::<()>();
    let (addr, _listener) = scripted_hub(move |mut s| {
        s.write_all(&raw_frame(&format!(r#"{{"type":"error","reason":"{words}"}}"#)))
            .unwrap();
        // The test looks, then lets the coded one go.
        let _ = went.recv();
        s.write_all(&raw_frame(&format!(
            r#"{{"type":"error","code":"not_reading","reason":"{words}"}}"#
        )))
        .unwrap();
        std::thread::sleep(Duration::from_secs(5));
    });
    let a = TcpLink::connect(&addr, "A", None, HaltSignal::default()).expect("A connects");
    assert!(
        within(Duration::from_secs(5), || a.last_error()
            == Some(LastError::Other(words.into()))),
        "the uncoded error is not kept: {:?}",
        a.last_error()
    );
    assert!(a.connected(), "an uncoded error ended the connection");
    go.send(()).unwrap();
    assert!(
        within(Duration::from_secs(5), || !a.connected()),
        "a coded error did not end the connection"
    );
    assert_eq!(
        a.last_error(),
        Some(LastError::Lost(format!("the hub said: {words}")))
    );
}
