//! Error codes shared by the Nexus, its protocol parser and the Usbor
//! firmware (`com.robix.internal.ParseError`; docs/rascal.md, "Robix error codes"),
//! with their texts. Texts marked "guess" are not in the design notes; the
//! numbers are.

pub const TOKEN_TOO_LONG: i64 = 100;
pub const NUMBER_INVALID: i64 = 101;
pub const OUT_OF_RANGE: i64 = 102;
pub const END_EXPECTED: i64 = 103;
pub const NOT_RECOGNIZED: i64 = 104;
pub const DUP_DIGOUT: i64 = 105;
pub const DUP_SERVO: i64 = 106;
pub const MOVE_TYPE: i64 = 107;
pub const TO_NOT_BY: i64 = 108;
pub const INVALID_OPTION: i64 = 109;
pub const STATE_EXPECTED: i64 = 110;
pub const READ_ONLY: i64 = 111;
pub const UNEXPECTED_ELEMENT: i64 = 124;
pub const CANNOT_NOW: i64 = 130;
pub const WRONG_SERVO_TYPE: i64 = 131;
pub const LITERAL_EXPECTED: i64 = 500;
pub const SYMBOL_EXPECTED: i64 = 501;
pub const INVALID_POD: i64 = 502;
pub const INVALID_SERVO: i64 = 503;
pub const INVALID_DIGOUT: i64 = 504;
pub const INVALID_SENSOR: i64 = 505;
pub const INVALID_SERVO_LIST: i64 = 508;
pub const INVALID_DIGOUT_LIST: i64 = 510;
pub const MISPLACED_END: i64 = 511;
pub const NOT_IN_MACRO: i64 = 512;
pub const RECURSION: i64 = 513;
pub const UNKNOWN_USBOR: i64 = 514;
pub const RESYNC: i64 = 515;
pub const UNKNOWN_ENTITY: i64 = 516;
pub const PAUSE: i64 = 517;
pub const UNKNOWN_CAMERA: i64 = 518;

/// The message text of a code (`errMsg` without the `" - token"` part).
pub fn text(code: i64) -> &'static str {
    match code {
        TOKEN_TOO_LONG => "Token too long.",
        NUMBER_INVALID => "Number is invalid.",
        OUT_OF_RANGE => "Number is out of range.",
        END_EXPECTED => "End of command expected.",
        NOT_RECOGNIZED => "Command not recognized.",
        DUP_DIGOUT => "Duplicate digout number.",
        DUP_SERVO => "Duplicate servo number.",
        MOVE_TYPE => "Move type required: to, by.",
        TO_NOT_BY => "Requires 'to', not 'by'.",
        INVALID_OPTION => "Invalid option.",
        STATE_EXPECTED => "State expected: on, off.",
        READ_ONLY => "Servo property is read-only.",
        UNEXPECTED_ELEMENT => "Unexpected element encountered.",
        CANNOT_NOW => "Cannot perform task at this time.",
        WRONG_SERVO_TYPE => "Move not allowed for this type of servo.",
        LITERAL_EXPECTED => "Literal expected.", // guess
        SYMBOL_EXPECTED => "Symbol expected.",   // guess
        INVALID_POD => "Invalid pod ID.",
        INVALID_SERVO => "Invalid servo ID.",   // guess (wording)
        INVALID_DIGOUT => "Invalid digout ID.", // guess (wording)
        INVALID_SENSOR => "Invalid sensor ID.", // guess (wording)
        INVALID_SERVO_LIST => "Invalid servo list.",
        INVALID_DIGOUT_LIST => "Invalid digout list.",
        MISPLACED_END => "Misplaced 'end' keyword.",
        NOT_IN_MACRO => "Not allowed in macro definitions.",
        RECURSION => "Cannot call the same macro in its own definition.",
        UNKNOWN_USBOR => "Unknown Usbor.",
        RESYNC => "Cannot perform task at this time. Resynchronizing.",
        UNKNOWN_ENTITY => "Unknown entity reference.", // guess
        PAUSE => "Please use 'wait'. 'wait' replaces 'pause'.",
        UNKNOWN_CAMERA => "Unknown camera.",
        _ => "Error.",
    }
}

/// `errMsg` of a protocol error reply: the text, then `" - token"` when
/// there is a token (`Invalid pod ID. - 9`).
pub fn reply_text(code: i64, token: Option<&str>) -> String {
    match token {
        Some(t) => format!("{} - {t}", text(code)),
        None => text(code).to_string(),
    }
}
