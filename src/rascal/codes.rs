//! Error codes shared by the Nexus, its protocol parser and the Usbor
//! firmware (docs/rascal.md, "Robix error codes"), with their texts: every text here is the one
//! the real Nexus sent for that code (observed by making a simulated Usbor
//! refuse a command with each code); codes it has no text for are
//! "Unknown error.".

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
pub const INVALID_SENSOR_TYPE: i64 = 506;
pub const INCOMPLETE_IDENTIFY: i64 = 507;
pub const INVALID_SERVO_LIST: i64 = 508;
pub const INVALID_SENSOR_LIST: i64 = 509;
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
        0 => "No error.",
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
        112 => "XML element not recognized.",
        113 => "XML attribute not recognized.",
        114 => "Invalid XML attribute for element.",
        115 => "'=' expected.",
        116 => "'\"' expected.",
        117 => "'>' expected.",
        118 => "Invalid XML element nesting.",
        119 => "Non-matching XML element end tag.",
        120 => "Unexpected character data encountered.",
        121 => "Malformed XML message.",
        122 => "Invalid XML root element.",
        123 => "XML keyword not allowed in input message.",
        UNEXPECTED_ELEMENT => "Unexpected element encountered.",
        125 => "Unexpected element innards encountered.",
        126 => "Message ID expected.",
        127 => "Pod ID expected.",
        128 => "Script command ID expected.",
        129 => "Parameter value expected.",
        CANNOT_NOW => "Cannot perform task at this time.",
        WRONG_SERVO_TYPE => "Move not allowed for this type of servo.",
        LITERAL_EXPECTED => "Literal expected.",
        SYMBOL_EXPECTED => "Symbol expected.",
        INVALID_POD => "Invalid pod ID.",
        INVALID_SERVO => "Invalid servo ID.",
        INVALID_DIGOUT => "Invalid digout ID.",
        INVALID_SENSOR => "Invalid sensor ID.",
        INVALID_SENSOR_TYPE => "Invalid sensor type.",
        INCOMPLETE_IDENTIFY => "Incomplete 'identify' message.",
        INVALID_SERVO_LIST => "Invalid servo list.",
        INVALID_SENSOR_LIST => "Invalid sensor list.",
        INVALID_DIGOUT_LIST => "Invalid digout list.",
        MISPLACED_END => "Misplaced 'end' keyword.",
        NOT_IN_MACRO => "Not allowed in macro definitions.",
        RECURSION => "Cannot call the same macro in its own definition.",
        UNKNOWN_USBOR => "Unknown Usbor.",
        RESYNC => "Cannot perform task at this time. Resynchronizing.",
        UNKNOWN_ENTITY => "Invalid XML escape sequence.",
        PAUSE => "Please use 'wait'. 'wait' replaces 'pause'.",
        // Only the camera handshake says so; as a code it has no text.
        UNKNOWN_CAMERA => "Unknown camera.",
        _ => "Unknown error.",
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
