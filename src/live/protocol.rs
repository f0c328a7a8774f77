//! The Foxglove WebSocket protocol v1 messages the live view speaks: what the server
//! sends (serverInfo, advertise, status, Message Data) and the client ops it reads
//! (subscribe, unsubscribe). Pure: text and bytes in, text and bytes out.

use std::collections::BTreeMap;

use serde::Serialize;
use serde_json::Value;

/// The Foxglove WebSocket protocol v1, whose spec (foxglove/ws-protocol) this follows.
pub const SUBPROTOCOL: &str = "foxglove.websocket.v1";
/// The name the Foxglove SDK's servers use for the same protocol family.
pub const SDK_SUBPROTOCOL: &str = "foxglove.sdk.v1";
/// What the server accepts, preferred first: the one whose spec it implements wins
/// when a client offers both, whatever the client's order.
pub const SUBPROTOCOLS: [&str; 2] = [SUBPROTOCOL, SDK_SUBPROTOCOL];

/// The subprotocol to select among a handshake's `Sec-WebSocket-Protocol` values (each
/// a comma-separated list), if the client offered one of ours.
pub fn choose_subprotocol<'a>(headers: impl IntoIterator<Item = &'a str>) -> Option<&'static str> {
    let offered: Vec<&str> = headers
        .into_iter()
        .flat_map(|h| h.split(','))
        .map(str::trim)
        .collect();
    SUBPROTOCOLS.into_iter().find(|ours| offered.contains(ours))
}
/// Opcode of a binary Message Data frame.
pub const MESSAGE_DATA_OPCODE: u8 = 0x01;
/// Opcode, u32 subscription id, u64 log time.
pub const MESSAGE_DATA_HEADER_BYTES: usize = 1 + 4 + 8;

/// A status message's level.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum StatusLevel {
    Info = 0,
    Warning = 1,
    Error = 2,
}

/// One advertised channel.
#[derive(Debug, Clone, PartialEq, Serialize)]
#[serde(rename_all = "camelCase")]
pub struct Channel {
    pub id: u32,
    pub topic: &'static str,
    pub encoding: &'static str,
    pub schema_name: &'static str,
    pub schema: String,
    pub schema_encoding: &'static str,
}

/// The serverInfo message; no capability: the clients only subscribe.
pub fn server_info(name: &str, metadata: &BTreeMap<String, String>, session_id: &str) -> String {
    serde_json::json!({
        "op": "serverInfo",
        "name": name,
        "capabilities": [],
        // For client publishing and services, neither of which is offered.
        "supportedEncodings": [],
        "metadata": metadata,
        "sessionId": session_id,
    })
    .to_string()
}

pub fn advertise(channels: &[Channel]) -> String {
    serde_json::json!({ "op": "advertise", "channels": channels }).to_string()
}

pub fn status(level: StatusLevel, message: &str) -> String {
    serde_json::json!({ "op": "status", "level": level as u8, "message": message }).to_string()
}

/// A Message Data frame: opcode, subscription id (u32 LE), log time in ns (u64 LE), payload.
pub fn message_data(subscription_id: u32, log_time_ns: u64, payload: &[u8]) -> Vec<u8> {
    let mut out = Vec::with_capacity(MESSAGE_DATA_HEADER_BYTES + payload.len());
    out.push(MESSAGE_DATA_OPCODE);
    out.extend_from_slice(&subscription_id.to_le_bytes());
    out.extend_from_slice(&log_time_ns.to_le_bytes());
    out.extend_from_slice(payload);
    out
}

/// A subscription a client asked for.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub struct Subscription {
    pub id: u32,
    pub channel_id: u32,
}

/// What a client's text message asks.
#[derive(Debug, Clone, PartialEq, Eq)]
pub enum ClientOp {
    Subscribe(Vec<Subscription>),
    Unsubscribe(Vec<u32>),
    /// An op this server does not implement (client publishing, parameters, services…).
    Unknown(String),
}

/// Reads one client text message; the error says what is wrong with it, for a status.
pub fn parse_client(text: &str) -> Result<ClientOp, String> {
    let v: Value = serde_json::from_str(text).map_err(|e| format!("not JSON: {e}"))?;
    let op = v
        .get("op")
        .and_then(Value::as_str)
        .ok_or("a message needs a string field \"op\"")?;
    match op {
        "subscribe" => {
            let subs = array(&v, "subscriptions")?;
            subs.iter()
                .map(|s| {
                    Ok(Subscription {
                        id: u32_field(s, "id", "subscriptions[].id")?,
                        channel_id: u32_field(s, "channelId", "subscriptions[].channelId")?,
                    })
                })
                .collect::<Result<_, String>>()
                .map(ClientOp::Subscribe)
        }
        "unsubscribe" => array(&v, "subscriptionIds")?
            .iter()
            .map(|id| {
                as_u32(id).ok_or_else(|| "subscriptionIds[] must be integers from 0 to 2^32-1".to_string())
            })
            .collect::<Result<_, String>>()
            .map(ClientOp::Unsubscribe),
        other => Ok(ClientOp::Unknown(other.to_string())),
    }
}

fn array<'a>(v: &'a Value, key: &str) -> Result<&'a Vec<Value>, String> {
    v.get(key)
        .and_then(Value::as_array)
        .ok_or_else(|| format!("{} needs an array \"{key}\"", v["op"]))
}

fn as_u32(v: &Value) -> Option<u32> {
    v.as_u64().and_then(|n| u32::try_from(n).ok())
}

fn u32_field(v: &Value, key: &str, what: &str) -> Result<u32, String> {
    v.get(key)
        .and_then(as_u32)
        .ok_or_else(|| format!("{what} must be an integer from 0 to 2^32-1"))
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn the_ws_protocol_is_preferred_and_the_sdk_name_accepted() {
        let v1 = "foxglove.websocket.v1";
        let sdk = "foxglove.sdk.v1";
        assert_eq!(choose_subprotocol([v1]), Some(v1));
        assert_eq!(choose_subprotocol([sdk]), Some(sdk));
        assert_eq!(
            choose_subprotocol(["foxglove.sdk.v1, foxglove.websocket.v1"]),
            Some(v1)
        );
        assert_eq!(choose_subprotocol(["x", " foxglove.sdk.v1 "]), Some(sdk));
        assert_eq!(
            choose_subprotocol(["foxglove.websocket.v2, foxglove.sdk.v2"]),
            None
        );
        assert_eq!(choose_subprotocol([]), None);
    }

    #[test]
    fn message_data_header_is_opcode_then_little_endian_id_and_time() {
        let got = message_data(0x0403_0201, 0x0c0b_0a09_0807_0605, b"{}");
        // By hand: 0x01; 01 02 03 04; 05 06 07 08 09 0a 0b 0c; '{' '}'.
        let want = [
            0x01, 0x01, 0x02, 0x03, 0x04, 0x05, 0x06, 0x07, 0x08, 0x09, 0x0a, 0x0b, 0x0c, b'{', b'}',
        ];
        assert_eq!(got, want);
        assert_eq!(MESSAGE_DATA_HEADER_BYTES, 13);
        // One period's log time: 1.7e18 ns, subscription 7.
        let t = 1_700_000_000_123_456_789u64;
        let m = message_data(7, t, b"x");
        assert_eq!(&m[1..5], &[7, 0, 0, 0]);
        assert_eq!(u64::from_le_bytes(m[5..13].try_into().unwrap()), t);
        assert_eq!(m[13], b'x');
    }

    #[test]
    fn advertise_names_every_field_of_a_channel() {
        let text = advertise(&[Channel {
            id: 1,
            topic: "/saac/cycle",
            encoding: "json",
            schema_name: "saac.Cycle",
            schema: "{}".into(),
            schema_encoding: "jsonschema",
        }]);
        let v: Value = serde_json::from_str(&text).unwrap();
        assert_eq!(v["op"], "advertise");
        let c = &v["channels"][0];
        let keys: Vec<&str> = c.as_object().unwrap().keys().map(String::as_str).collect();
        assert_eq!(
            keys,
            [
                "encoding",
                "id",
                "schema",
                "schemaEncoding",
                "schemaName",
                "topic"
            ]
        );
        assert_eq!(c["id"], 1);
        assert_eq!(c["topic"], "/saac/cycle");
        assert_eq!(c["encoding"], "json");
        assert_eq!(c["schemaName"], "saac.Cycle");
        assert_eq!(c["schemaEncoding"], "jsonschema");
        assert_eq!(c["schema"], "{}");
    }

    #[test]
    fn server_info_has_no_capabilities_and_its_session() {
        let meta = BTreeMap::from([("profile".to_string(), "spring-plate".to_string())]);
        let v: Value = serde_json::from_str(&server_info("saac", &meta, "42")).unwrap();
        assert_eq!(v["op"], "serverInfo");
        assert_eq!(v["capabilities"], serde_json::json!([]));
        assert_eq!(v["supportedEncodings"], serde_json::json!([]));
        assert_eq!(v["metadata"]["profile"], "spring-plate");
        assert_eq!(v["sessionId"], "42");
        let s: Value = serde_json::from_str(&status(StatusLevel::Error, "bad")).unwrap();
        assert_eq!(
            s,
            serde_json::json!({"op": "status", "level": 2, "message": "bad"})
        );
    }

    #[test]
    fn client_ops_parse_and_bad_ones_say_why() {
        assert_eq!(
            parse_client(
                r#"{"op":"subscribe","subscriptions":[{"id":0,"channelId":3},{"id":9,"channelId":1}]}"#
            ),
            Ok(ClientOp::Subscribe(vec![
                Subscription { id: 0, channel_id: 3 },
                Subscription { id: 9, channel_id: 1 }
            ]))
        );
        assert_eq!(
            parse_client(r#"{"op":"unsubscribe","subscriptionIds":[0,1]}"#),
            Ok(ClientOp::Unsubscribe(vec![0, 1]))
        );
        assert_eq!(
            parse_client(r#"{"op":"getParameters","parameterNames":[]}"#),
            Ok(ClientOp::Unknown("getParameters".into()))
        );
        for bad in [
            "",
            "not json",
            "[1,2]",
            r#"{"op":3}"#,
            r#"{"op":"subscribe"}"#,
            r#"{"op":"subscribe","subscriptions":[{"id":-1,"channelId":1}]}"#,
            r#"{"op":"subscribe","subscriptions":[{"id":4294967296,"channelId":1}]}"#,
            r#"{"op":"subscribe","subscriptions":[{"id":1}]}"#,
            r#"{"op":"unsubscribe","subscriptionIds":["a"]}"#,
        ] {
            assert!(parse_client(bad).is_err(), "{bad}");
        }
    }
}
