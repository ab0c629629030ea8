//! Who may talk to the demo: only its own page, opened from the URL it printed.
//!
//! Without these checks any web page open in the user's browser could pause
//! the demo or move ω (a cross-site `POST` needs no permission), and a page
//! on a domain that re-resolves to 127.0.0.1 (DNS rebinding) could read
//! `/api/meta` and `/api/state`. Every request passes, in this order:
//!
//! 1. **Host.** `Host` must name this server: the bound address, or
//!    `localhost` (and the loopback address of the bound family when bound to
//!    loopback), with the bound port. A rebinding page's requests carry *its*
//!    domain in `Host`, so they stop here. Bound to an unspecified address
//!    (`--bind 0.0.0.0` / `::`), any IP literal is accepted with our port: the
//!    machine's addresses are not known in advance, and an IP literal cannot
//!    be rebound (only names can).
//! 2. **Origin.** When the browser sends `Origin` (every cross-origin request
//!    and every `POST`), it must be the page's own, `http://` + the `Host`
//!    just checked.
//! 3. **Token** (routes under `/api/`). A random 128-bit token made per run is
//!    in the printed URL (`http://127.0.0.1:8787/?token=…`, as notebook
//!    servers do); the page reads it from its own address and sends it as the
//!    `X-D3PO-Token` header on `fetch`, and as the `token` query parameter on
//!    `EventSource` (which cannot set headers). The server accepts either
//!    form on every API route, so `curl 'http://…/api/state?token=…'` works.
//!    A header rather than a cookie: a cookie is *ambient* (the browser
//!    attaches it to any request to the host, whoever made the page — the
//!    very thing cross-site request forgery uses), and cookies ignore the
//!    port, so two demos on one machine would overwrite each other's. A
//!    header is only sent by code that already knows the token. The page, its
//!    script and its style hold no secret and are served without the token,
//!    so a page opened without it can say what is missing.
//! 4. **Content type.** A `POST` must say `Content-Type: application/json`:
//!    an HTML form or a "simple" cross-site `fetch` can only send
//!    `text/plain`, form encodings or multipart.
//!
//! A request that fails any check gets `403` with a one-line plain-text
//! reason and reaches no handler.

use std::net::{IpAddr, SocketAddr};
use std::sync::Arc;

use axum::extract::{Request, State};
use axum::http::uri::Authority;
use axum::http::{HeaderMap, Method, StatusCode, header};
use axum::middleware::Next;
use axum::response::{IntoResponse, Response};

/// Header the page sends the token in.
pub const TOKEN_HEADER: &str = "x-d3po-token";
/// Query parameter carrying the token (the printed URL, `EventSource`).
pub const TOKEN_PARAM: &str = "token";

/// The checks of one server: its address and its token.
pub struct Guard {
    addr: SocketAddr,
    token: String,
}

impl Guard {
    /// A guard for a server listening on `addr` with this run's `token`.
    pub fn new(addr: SocketAddr, token: String) -> Guard {
        Guard { addr, token }
    }

    /// A fresh token: 16 bytes from the operating system's generator, in hex.
    pub fn random_token() -> anyhow::Result<String> {
        use rand::TryRngCore as _;
        let mut bytes = [0u8; 16];
        rand::rngs::OsRng
            .try_fill_bytes(&mut bytes)
            .map_err(|e| anyhow::anyhow!("cannot draw the demo's access token: {e}"))?;
        Ok(bytes.iter().map(|b| format!("{b:02x}")).collect())
    }

    /// The token.
    pub fn token(&self) -> &str {
        &self.token
    }

    /// `Ok` if the request may proceed, else the reason for the 403.
    pub fn check(
        &self,
        method: &Method,
        path: &str,
        query: Option<&str>,
        headers: &HeaderMap,
    ) -> Result<(), &'static str> {
        let host = headers
            .get(header::HOST)
            .and_then(|h| h.to_str().ok())
            .ok_or("no Host header")?;
        let (host, port) = authority(host).ok_or("malformed Host header")?;
        if !self.is_our_host(&host, port) {
            return Err("the Host header does not name this demo");
        }
        if let Some(origin) = headers.get(header::ORIGIN) {
            let ours = origin
                .to_str()
                .ok()
                .and_then(|o| o.strip_prefix("http://"))
                .and_then(authority)
                .is_some_and(|(o_host, o_port)| o_host == host && o_port == port);
            if !ours {
                return Err("cross-origin request: only the demo's own page may call it");
            }
        }
        if path.starts_with("/api/") && !self.has_token(query, headers) {
            return Err(
                "missing or wrong token: open the URL `d3po-train demo` printed (…/?token=…)",
            );
        }
        if method == Method::POST && !is_json(headers) {
            return Err("a POST must have Content-Type: application/json");
        }
        Ok(())
    }

    fn is_our_host(&self, host: &str, port: u16) -> bool {
        if port != self.addr.port() {
            return false;
        }
        if host == "localhost" {
            return true;
        }
        let Some(ip) = ip_literal(host) else {
            return false;
        };
        let bound = self.addr.ip();
        ip == bound
            || bound.is_unspecified()
            || (bound.is_loopback() && ip.is_loopback() && ip.is_ipv4() == bound.is_ipv4())
    }

    fn has_token(&self, query: Option<&str>, headers: &HeaderMap) -> bool {
        let from_header = headers.get(TOKEN_HEADER).map(|v| v.as_bytes());
        let from_query = query.and_then(|q| {
            q.split('&')
                .find_map(|pair| pair.strip_prefix(TOKEN_PARAM)?.strip_prefix('='))
                .map(str::as_bytes)
        });
        from_header
            .or(from_query)
            .is_some_and(|given| same_bytes(given, self.token.as_bytes()))
    }
}

/// `host[:port]` → (lower-case host, port; 80 when absent, as browsers omit it).
/// IPv6 hosts keep their brackets (`[::1]`).
fn authority(text: &str) -> Option<(String, u16)> {
    let a: Authority = text.parse().ok()?;
    // No user info: a Host or Origin never has one.
    if a.as_str().contains('@') {
        return None;
    }
    Some((a.host().to_ascii_lowercase(), a.port_u16().unwrap_or(80)))
}

/// The address of an IP-literal host (`127.0.0.1`, `[::1]`), else `None`.
fn ip_literal(host: &str) -> Option<IpAddr> {
    let bare = host
        .strip_prefix('[')
        .and_then(|h| h.strip_suffix(']'))
        .unwrap_or(host);
    bare.parse().ok()
}

/// `application/json`, any case, with or without parameters (`; charset=utf-8`).
fn is_json(headers: &HeaderMap) -> bool {
    headers
        .get(header::CONTENT_TYPE)
        .and_then(|v| v.to_str().ok())
        .and_then(|v| v.split(';').next())
        .is_some_and(|essence| essence.trim().eq_ignore_ascii_case("application/json"))
}

/// Equality whose time does not depend on where the inputs differ, so the
/// token cannot be found byte by byte from response times.
fn same_bytes(a: &[u8], b: &[u8]) -> bool {
    a.len() == b.len() && a.iter().zip(b).fold(0u8, |acc, (x, y)| acc | (x ^ y)) == 0
}

/// The axum middleware: [`Guard::check`] before every route.
pub async fn enforce(State(guard): State<Arc<Guard>>, req: Request, next: Next) -> Response {
    let verdict = guard.check(
        req.method(),
        req.uri().path(),
        req.uri().query(),
        req.headers(),
    );
    match verdict {
        Ok(()) => next.run(req).await,
        Err(reason) => (
            StatusCode::FORBIDDEN,
            [(header::CONTENT_TYPE, "text/plain; charset=utf-8")],
            format!("{reason}\n"),
        )
            .into_response(),
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use axum::http::HeaderValue;

    const TOKEN: &str = "0123456789abcdef0123456789abcdef";

    fn guard(addr: &str) -> Guard {
        Guard::new(addr.parse().unwrap(), TOKEN.into())
    }

    fn headers(pairs: &[(&'static str, &str)]) -> HeaderMap {
        let mut h = HeaderMap::new();
        for (k, v) in pairs {
            h.insert(*k, HeaderValue::from_str(v).unwrap());
        }
        h
    }

    fn get(g: &Guard, host: &str) -> Result<(), &'static str> {
        g.check(
            &Method::GET,
            "/api/state",
            None,
            &headers(&[("host", host), (TOKEN_HEADER, TOKEN)]),
        )
    }

    #[test]
    fn hosts_are_the_bound_address_or_localhost_with_the_port() {
        let g = guard("127.0.0.1:8787");
        for ok in [
            "127.0.0.1:8787",
            "localhost:8787",
            "LOCALHOST:8787",
            "127.0.0.2:8787",
        ] {
            assert_eq!(get(&g, ok), Ok(()), "{ok}");
        }
        for bad in [
            "evil.example:8787",
            "evil.example",
            "127.0.0.1:8788",
            "127.0.0.1",
            "localhost",
            "[::1]:8787",
            "10.0.0.1:8787",
            "localhost.evil.example:8787",
            "user@127.0.0.1:8787",
            "",
        ] {
            assert!(get(&g, bad).is_err(), "{bad}");
        }
        let v6 = guard("[::1]:9000");
        assert_eq!(get(&v6, "[::1]:9000"), Ok(()));
        assert_eq!(get(&v6, "localhost:9000"), Ok(()));
        assert!(get(&v6, "127.0.0.1:9000").is_err());
        // A LAN address: itself and localhost, nothing else.
        let lan = guard("192.168.1.5:80");
        assert_eq!(get(&lan, "192.168.1.5"), Ok(()));
        assert_eq!(get(&lan, "192.168.1.5:80"), Ok(()));
        assert!(get(&lan, "192.168.1.6").is_err());
        assert!(get(&lan, "router.lan").is_err());
        // Unspecified: any IP literal, never a name but localhost.
        let any = guard("0.0.0.0:8787");
        assert_eq!(get(&any, "10.1.2.3:8787"), Ok(()));
        assert_eq!(get(&any, "[fe80::1]:8787"), Ok(()));
        assert!(get(&any, "evil.example:8787").is_err());
        assert!(get(&any, "10.1.2.3:8788").is_err());
        let no_host = g.check(
            &Method::GET,
            "/api/state",
            None,
            &headers(&[(TOKEN_HEADER, TOKEN)]),
        );
        assert_eq!(no_host, Err("no Host header"));
    }

    #[test]
    fn origins_must_be_the_page_itself() {
        let g = guard("127.0.0.1:8787");
        let post = |host: &str, origin: &str| {
            g.check(
                &Method::POST,
                "/api/control",
                None,
                &headers(&[
                    ("host", host),
                    ("origin", origin),
                    ("content-type", "application/json"),
                    (TOKEN_HEADER, TOKEN),
                ]),
            )
        };
        assert_eq!(post("127.0.0.1:8787", "http://127.0.0.1:8787"), Ok(()));
        assert_eq!(post("localhost:8787", "http://localhost:8787"), Ok(()));
        for bad in [
            "http://evil.example",
            "http://127.0.0.1:8788",
            "https://127.0.0.1:8787",
            "http://localhost:8787", // another origin than the page at 127.0.0.1
            "null",
            "http://127.0.0.1:8787/path",
        ] {
            assert!(post("127.0.0.1:8787", bad).is_err(), "{bad}");
        }
    }

    #[test]
    fn api_routes_need_the_token_and_posts_json() {
        let g = guard("127.0.0.1:8787");
        let host = ("host", "127.0.0.1:8787");
        let check = |m: Method, path: &str, q: Option<&str>, h: &[(&'static str, &str)]| {
            g.check(&m, path, q, &headers(h))
        };
        assert_eq!(check(Method::GET, "/", None, &[host]), Ok(()));
        assert_eq!(check(Method::GET, "/app.js", None, &[host]), Ok(()));
        assert!(check(Method::GET, "/api/state", None, &[host]).is_err());
        assert!(check(Method::GET, "/api/meta", None, &[host, (TOKEN_HEADER, "0")]).is_err());
        let wrong = "0123456789abcdef0123456789abcdee";
        assert!(
            check(
                Method::GET,
                "/api/events",
                Some(&format!("token={wrong}")),
                &[host]
            )
            .is_err()
        );
        assert_eq!(
            check(
                Method::GET,
                "/api/events",
                Some(&format!("x=1&token={TOKEN}")),
                &[host]
            ),
            Ok(())
        );
        let json = ("content-type", "application/json; charset=utf-8");
        let tok = (TOKEN_HEADER, TOKEN);
        assert_eq!(
            check(Method::POST, "/api/pref", None, &[host, tok, json]),
            Ok(())
        );
        for ct in [
            "text/plain",
            "application/x-www-form-urlencoded",
            "multipart/form-data",
            "application/jsonx",
        ] {
            let r = check(
                Method::POST,
                "/api/pref",
                None,
                &[host, tok, ("content-type", ct)],
            );
            assert!(r.is_err(), "{ct}");
        }
        assert!(check(Method::POST, "/api/pref", None, &[host, tok]).is_err());
    }

    #[test]
    fn tokens_are_fresh_hex() {
        let (a, b) = (
            Guard::random_token().unwrap(),
            Guard::random_token().unwrap(),
        );
        assert_eq!(a.len(), 32);
        assert!(a.bytes().all(|c| c.is_ascii_hexdigit()));
        assert_ne!(a, b);
    }
}
