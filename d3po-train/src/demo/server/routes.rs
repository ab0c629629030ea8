//! The HTTP API and the page.
//!
//! | route | |
//! |---|---|
//! | `GET /`, `/app.js`, `/style.css` | the page, compiled into the binary |
//! | `GET /api/meta` | env, objectives, dimensions, service names, view |
//! | `GET /api/state` | ω in force + seq, applied seq, controls, policy pid |
//! | `GET /api/events` | server-sent events: `state` and `tel` (one per env step) |
//! | `POST /api/pref` | `{"weights":[…]}` or `{"index":i,"value":v}` → `{seq, pref}`; 400 + `{error}` if invalid |
//! | `POST /api/control` | `{"action":"pause"|"resume"|"reset"}` or `{"steps_per_second":x}`; 400 if invalid |
//!
//! Every request first passes [`guard`](super::guard): its own `Host` and
//! `Origin`, the run's token on `/api/…`, JSON `POST`s; else 403.

use std::convert::Infallible;
use std::sync::Arc;
use std::time::Instant;

use axum::Router;
use axum::body::Bytes;
use axum::extract::State;
use axum::http::{StatusCode, header};
use axum::response::sse::{Event as SseEvent, KeepAlive, Sse};
use axum::response::{IntoResponse, Response};
use axum::routing::{get, post};
use futures_util::stream::{self, Stream, StreamExt};
use serde_json::{Value, json};
use tokio::sync::{broadcast, oneshot};

use super::command::Command;
use super::guard::{self, Guard};
use super::state::{Event, Shared};
use crate::demo::pref_request;
use crate::demo::wire::{ControlState, SPEED_RANGE};

const INDEX_HTML: &str = include_str!("../assets/index.html");
const APP_JS: &str = include_str!("../assets/app.js");
const STYLE_CSS: &str = include_str!("../assets/style.css");

/// The router, with `shared` as state, behind `guard`.
pub fn router(shared: Arc<Shared>, guard: Arc<Guard>) -> Router {
    Router::new()
        .route(
            "/",
            get(|| async { asset("text/html; charset=utf-8", INDEX_HTML) }),
        )
        .route(
            "/app.js",
            get(|| async { asset("text/javascript; charset=utf-8", APP_JS) }),
        )
        .route(
            "/style.css",
            get(|| async { asset("text/css; charset=utf-8", STYLE_CSS) }),
        )
        .route("/api/meta", get(meta))
        .route("/api/state", get(state))
        .route("/api/events", get(events))
        .route("/api/pref", post(set_pref))
        .route("/api/control", post(control))
        .with_state(shared)
        .layer(axum::middleware::from_fn_with_state(guard, guard::enforce))
}

fn asset(content_type: &'static str, body: &'static str) -> Response {
    (
        [
            (header::CONTENT_TYPE, content_type),
            (header::CACHE_CONTROL, "no-cache"),
            // The page's URL carries the token: never send it on as a Referer,
            // and let no other site frame the page.
            (header::REFERRER_POLICY, "no-referrer"),
            (header::CONTENT_SECURITY_POLICY, "frame-ancestors 'none'"),
        ],
        body,
    )
        .into_response()
}

fn json_body(status: StatusCode, body: String) -> Response {
    (status, [(header::CONTENT_TYPE, "application/json")], body).into_response()
}

fn error(status: StatusCode, message: impl Into<String>) -> Response {
    json_body(status, json!({ "error": message.into() }).to_string())
}

async fn meta(State(s): State<Arc<Shared>>) -> Response {
    json_body(StatusCode::OK, s.meta.clone())
}

async fn state(State(s): State<Arc<Shared>>) -> Response {
    json_body(StatusCode::OK, s.state_json())
}

/// Starts with the current state and the latest frame, so a page that
/// (re)connects is complete at once; then live events. A page that lags
/// more than the buffer skips the missed frames.
async fn events(
    State(s): State<Arc<Shared>>,
) -> Sse<impl Stream<Item = Result<SseEvent, Infallible>>> {
    let rx = s.subscribe();
    let mut first = vec![SseEvent::default().event("state").data(s.state_json())];
    if let Some(frame) = s.last_frame() {
        first.push(SseEvent::default().event("tel").data(&*frame));
    }
    let live = stream::unfold(rx, |mut rx| async move {
        loop {
            match rx.recv().await {
                Ok(Event { name, data }) => {
                    return Some((SseEvent::default().event(name).data(&*data), rx));
                }
                Err(broadcast::error::RecvError::Lagged(_)) => continue,
                Err(broadcast::error::RecvError::Closed) => return None,
            }
        }
    });
    Sse::new(stream::iter(first).chain(live).map(Ok)).keep_alive(KeepAlive::default())
}

async fn set_pref(State(s): State<Arc<Shared>>, body: Bytes) -> Response {
    let req = match pref_request::parse(&body, s.objectives) {
        Ok(r) => r,
        Err(msg) => return error(StatusCode::BAD_REQUEST, msg),
    };
    let _one_at_a_time = s.pref_update.lock().await;
    let (current, _) = s.pref_snapshot();
    let next = pref_request::apply(&current, &req);
    let (tx, rx) = oneshot::channel();
    let sent_at = Instant::now();
    let wire: Vec<f32> = next.iter().map(|&x| x as f32).collect();
    if s.commands.send(Command::Publish(wire, tx)).is_err() {
        return error(
            StatusCode::SERVICE_UNAVAILABLE,
            "the iceoryx2 bridge has stopped",
        );
    }
    match rx.await {
        Ok(Ok(seq)) => {
            s.set_pref(next.clone(), seq, sent_at);
            json_body(
                StatusCode::OK,
                json!({ "seq": seq, "pref": next }).to_string(),
            )
        }
        Ok(Err(e)) => error(StatusCode::INTERNAL_SERVER_ERROR, e),
        Err(_) => error(
            StatusCode::SERVICE_UNAVAILABLE,
            "the iceoryx2 bridge has stopped",
        ),
    }
}

/// A checked control request.
#[derive(Clone, Copy, Debug, PartialEq)]
pub enum ControlRequest {
    /// Stop stepping.
    Pause,
    /// Continue stepping.
    Resume,
    /// Restart the current episode (same seed).
    Reset,
    /// Set the step rate.
    Speed(f32),
}

/// Parses `POST /api/control`'s body; the error is the 400 message.
pub fn parse_control(body: &[u8]) -> Result<ControlRequest, String> {
    let v: Value =
        serde_json::from_slice(body).map_err(|e| format!("the body is not valid JSON: {e}"))?;
    let Value::Object(map) = v else {
        return Err("expected a JSON object".into());
    };
    if map.len() != 1 {
        return Err("give exactly one of `action` or `steps_per_second`".into());
    }
    if let Some(a) = map.get("action") {
        return match a.as_str() {
            Some("pause") => Ok(ControlRequest::Pause),
            Some("resume") => Ok(ControlRequest::Resume),
            Some("reset") => Ok(ControlRequest::Reset),
            _ => Err(format!(
                "`action` must be \"pause\", \"resume\" or \"reset\", got {a}"
            )),
        };
    }
    if let Some(x) = map.get("steps_per_second") {
        let r = SPEED_RANGE;
        return match x.as_f64() {
            Some(v)
                if v.is_finite() && (f64::from(*r.start())..=f64::from(*r.end())).contains(&v) =>
            {
                Ok(ControlRequest::Speed(v as f32))
            }
            _ => Err(format!(
                "`steps_per_second` must be a number in [{}, {}], got {x}",
                r.start(),
                r.end()
            )),
        };
    }
    Err("give exactly one of `action` or `steps_per_second`".into())
}

async fn control(State(s): State<Arc<Shared>>, body: Bytes) -> Response {
    let req = match parse_control(&body) {
        Ok(r) => r,
        Err(msg) => return error(StatusCode::BAD_REQUEST, msg),
    };
    let c: ControlState = s.update_control(|c| match req {
        ControlRequest::Pause => c.paused = true,
        ControlRequest::Resume => c.paused = false,
        ControlRequest::Reset => c.reset_gen += 1,
        ControlRequest::Speed(v) => c.steps_per_second = v,
    });
    if s.commands.send(Command::Control(c)).is_err() {
        return error(
            StatusCode::SERVICE_UNAVAILABLE,
            "the iceoryx2 bridge has stopped",
        );
    }
    json_body(StatusCode::OK, s.state_json())
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn control_requests_are_checked() {
        assert_eq!(
            parse_control(br#"{"action":"pause"}"#),
            Ok(ControlRequest::Pause)
        );
        assert_eq!(
            parse_control(br#"{"action":"reset"}"#),
            Ok(ControlRequest::Reset)
        );
        assert_eq!(
            parse_control(br#"{"steps_per_second":40}"#),
            Ok(ControlRequest::Speed(40.0))
        );
        for bad in [
            r#"{"action":"explode"}"#,
            r#"{"action":1}"#,
            r#"{"steps_per_second":0}"#,
            r#"{"steps_per_second":-5}"#,
            r#"{"steps_per_second":"fast"}"#,
            r#"{"steps_per_second":1e9}"#,
            r#"{"action":"pause","steps_per_second":3}"#,
            r#"{}"#,
            "pause",
        ] {
            assert!(parse_control(bad.as_bytes()).is_err(), "{bad}");
        }
    }
}
