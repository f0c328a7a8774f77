//! The SDK's login, which is no JSON: the body `__login__\n<user>\n<digest>\n<sdk
//! version>\n`. The digest here is the hex SHA-256 of the password: the real cabinet's
//! format is unconfirmed (the SDK's wheel was only observed against a listener, and the
//! emulator accepts any digest). The reply's format is unknown too (`__login__\n0\n` was
//! accepted by the SDK), so a reply is taken as a refusal only when it says so.

use serde_json::Value;

use super::sha256;

const PREFIX: &[u8] = b"__login__\n";

/// The SDK version the client announces (the one whose wire format was observed).
pub const SDK_VERSION: &str = "0.24.0";

/// A reply that the SDK took as accepted; the emulator sends it.
pub const LOGIN_ACCEPTED: &[u8] = b"__login__\n0\n";

#[derive(Debug, Clone, PartialEq, Eq)]
pub struct Login {
    pub user: String,
    pub digest: String,
    pub sdk_version: String,
}

#[derive(Debug, Clone, PartialEq, Eq)]
pub enum LoginReply {
    Accepted,
    /// Why, as the cabinet said it.
    Refused(String),
}

/// The hex SHA-256 of the password (see the module's note on the format).
pub fn password_digest(password: &str) -> String {
    sha256::hex_digest(password.as_bytes())
}

/// The login body for `user` with `password`.
pub fn encode_login(user: &str, password: &str) -> Vec<u8> {
    format!(
        "__login__\n{user}\n{}\n{SDK_VERSION}\n",
        password_digest(password)
    )
    .into_bytes()
}

/// A login body (server side), or `None` if the body is something else.
pub fn parse_login(body: &[u8]) -> Option<Login> {
    let rest = std::str::from_utf8(body.strip_prefix(PREFIX)?).ok()?;
    let mut lines = rest.split('\n');
    let user = lines.next()?.to_owned();
    let digest = lines.next()?.to_owned();
    let sdk_version = lines.next().unwrap_or("").to_owned();
    Some(Login {
        user,
        digest,
        sdk_version,
    })
}

/// The cabinet's answer to the login. A refusal is: a JSON-RPC error, a JSON result that
/// is a non-zero integer, or `__login__\n<non-zero integer>`. Anything else is accepted.
pub fn parse_login_reply(body: &[u8]) -> LoginReply {
    if let Some(rest) = body.strip_prefix(PREFIX) {
        let first = std::str::from_utf8(rest)
            .ok()
            .and_then(|s| s.lines().next())
            .unwrap_or("");
        return match first.trim().parse::<i64>() {
            Ok(code) if code != 0 => LoginReply::Refused(format!("code {code}")),
            _ => LoginReply::Accepted,
        };
    }
    if let Ok(Value::Object(m)) = serde_json::from_slice::<Value>(body) {
        if let Some(e) = m.get("error") {
            let msg = e.get("message").and_then(Value::as_str).unwrap_or("");
            let code = e.get("code").and_then(Value::as_i64).unwrap_or(0);
            return LoginReply::Refused(format!("error {code}: {msg}"));
        }
        if let Some(code) = m.get("result").and_then(Value::as_i64) {
            if code != 0 {
                return LoginReply::Refused(format!("code {code}"));
            }
        }
    }
    LoginReply::Accepted
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn the_login_body_is_four_lines_with_the_hex_sha256_of_the_password() {
        assert_eq!(
            encode_login("aubo", "123456"),
            b"__login__\naubo\n8d969eef6ecad3c29a3a629280e686cf0c3f5d5a86aff3ca12020c923adc6c92\n0.24.0\n"
        );
        assert_eq!(
            parse_login(&encode_login("aubo", "123456")),
            Some(Login {
                user: "aubo".into(),
                digest: "8d969eef6ecad3c29a3a629280e686cf0c3f5d5a86aff3ca12020c923adc6c92".into(),
                sdk_version: "0.24.0".into()
            })
        );
        assert_eq!(parse_login(br#"{"id":"1"}"#), None);
    }

    #[test]
    fn a_login_reply_is_refused_only_when_it_says_so() {
        assert_eq!(parse_login_reply(LOGIN_ACCEPTED), LoginReply::Accepted);
        assert_eq!(parse_login_reply(b"__login__\n"), LoginReply::Accepted);
        assert_eq!(parse_login_reply(b"anything"), LoginReply::Accepted);
        assert_eq!(
            parse_login_reply(br#"{"id":"2","jsonrpc":"2.0","result":0}"#),
            LoginReply::Accepted
        );
        assert_eq!(
            parse_login_reply(b"__login__\n-1\n"),
            LoginReply::Refused("code -1".into())
        );
        assert_eq!(
            parse_login_reply(br#"{"id":"2","jsonrpc":"2.0","result":3}"#),
            LoginReply::Refused("code 3".into())
        );
        assert_eq!(
            parse_login_reply(br#"{"id":null,"jsonrpc":"2.0","error":{"code":-1,"message":"bad password"}}"#),
            LoginReply::Refused("error -1: bad password".into())
        );
    }
}
