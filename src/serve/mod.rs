//! `plan serve`: a local web app for one scene. An axum server on tokio answers the page's
//! requests with the library's own planning (C-space, roadmap, IK, collision, trajectories and
//! runs: nothing is computed in the browser but drawing), and serves the page's assets from the
//! binary ([`assets`]).
//!
//! The contract (SCENE.md): it binds `127.0.0.1` by default (`--port 0` picks a free port),
//! prints `http://127.0.0.1:PORT/` as the first line on stdout, runs until SIGINT or SIGTERM and
//! then returns (the binary exits 0). `GET /` is the page; `POST /api/plan` takes a scene TOML
//! body and answers the summary document, without the simulation unless `?simulate=true`;
//! invalid input answers HTTP 400 `{"error": "<one line>"}`. More routes: `GET /api/scene` (the
//! served scene), `POST /api/scene` (a scene file to load: validated, answered as the page edits
//! it), `GET /api/ws` (the WebSocket of live replanning: [`protocol`]).
//!
//! Safety: request bodies and WebSocket messages are limited to
//! [`protocol::MAX_MESSAGE_BYTES`]; every scene goes through [`crate::Scene::from_str`]; the
//! heavy work runs on blocking threads and a panic there answers HTTP 500 without taking the
//! server down; static files come from the embedded table only; nothing is written to disk; on
//! a loopback address requests whose `Host` is not the loopback name are refused (DNS
//! rebinding), and a WebSocket must come from the page's own origin.

pub mod answer;
pub mod assets;
pub mod protocol;

use std::collections::VecDeque;
use std::io::Write;
use std::net::{IpAddr, SocketAddr};
use std::path::PathBuf;
use std::sync::Arc;
use std::time::{Duration, Instant};

use axum::Router;
use axum::body::Bytes;
use axum::extract::ws::{Message, WebSocket, WebSocketUpgrade};
use axum::extract::{DefaultBodyLimit, RawQuery, State};
use axum::http::{HeaderMap, HeaderValue, StatusCode, Uri, header};
use axum::response::{IntoResponse, Response};
use axum::routing::get;
use serde_json::{Value as Json, json};
use tokio::sync::watch;

use answer::{Cache, plan_answer};
use protocol::{ClientMessage, MAX_MESSAGE_BYTES, PAGE_SCENE_NAME, scene_from};

/// What to serve, and where.
#[derive(Clone, Debug)]
pub struct ServeOptions {
    /// The scene's TOML text.
    pub scene_toml: String,
    /// Its name in errors (the file, or [`crate::DEFAULT_SCENE_NAME`]).
    pub scene_name: String,
    /// Where relative paths in scenes are resolved.
    pub base_dir: PathBuf,
    /// The address to bind.
    pub host: IpAddr,
    /// The port (0: any free port).
    pub port: u16,
}

/// Errors of the server itself (not of a request).
#[derive(Debug, thiserror::Error)]
pub enum ServeError {
    /// The scene to serve is invalid.
    #[error(transparent)]
    Scene(#[from] crate::Error),
    /// The address cannot be bound, or the runtime cannot start.
    #[error("cannot serve on {addr}: {error}")]
    Io {
        /// The address.
        addr: String,
        /// Why.
        error: std::io::Error,
    },
}

#[derive(Debug)]
struct AppState {
    options: ServeOptions,
    cache: Cache,
    /// The `Host` values accepted (empty: any, when bound beyond loopback).
    hosts: Vec<String>,
    shutdown: watch::Receiver<bool>,
}

/// Serves until SIGINT or SIGTERM. `on_url` is called once with the URL when the socket is
/// bound (the binary prints it as the first line on stdout).
///
/// # Errors
/// [`ServeError::Scene`] if the scene is invalid (checked before binding),
/// [`ServeError::Io`] if the address cannot be bound.
pub fn serve(options: ServeOptions, on_url: impl FnOnce(&str)) -> Result<(), ServeError> {
    crate::Scene::from_str(&options.scene_toml, options.scene_name.as_ref(), &options.base_dir)?;
    let addr = SocketAddr::new(options.host, options.port);
    let io = |error| ServeError::Io { addr: addr.to_string(), error };
    let runtime = tokio::runtime::Builder::new_multi_thread().enable_all().build().map_err(io)?;
    runtime.block_on(async move {
        let listener = tokio::net::TcpListener::bind(addr).await.map_err(io)?;
        let local = listener.local_addr().map_err(io)?;
        let url = format!("http://{local}/");
        let (stop_tx, stop_rx) = watch::channel(false);
        let hosts = if options.host.is_loopback() {
            let p = local.port();
            vec![format!("127.0.0.1:{p}"), format!("localhost:{p}"), format!("[::1]:{p}")]
        } else {
            Vec::new()
        };
        let state = Arc::new(AppState { options, cache: Cache::default(), hosts, shutdown: stop_rx.clone() });
        // the handlers are in place before the URL is announced: a signal sent as soon as the
        // URL is read ends the server cleanly (exit 0), never by the default action
        let signalled = shutdown_signal().map_err(io)?;
        on_url(&url);
        let app = router(state);
        let mut stopped = stop_rx.clone();
        let server = axum::serve(listener, app).with_graceful_shutdown(async move {
            let _ = stopped.wait_for(|s| *s).await;
        });
        let server = tokio::spawn(async move { server.await });
        signalled.await;
        let _ = stop_tx.send(true);
        // open WebSockets close on the signal; give requests in flight a moment
        let _ = tokio::time::timeout(Duration::from_secs(3), server).await;
        Ok(())
    })
}

/// Installs the SIGINT and SIGTERM handlers now and returns the future that ends on the first
/// of them.
#[cfg(unix)]
fn shutdown_signal() -> std::io::Result<impl std::future::Future<Output = ()>> {
    use tokio::signal::unix::{SignalKind, signal};
    let mut int = signal(SignalKind::interrupt())?;
    let mut term = signal(SignalKind::terminate())?;
    Ok(async move {
        tokio::select! {
            _ = int.recv() => {},
            _ = term.recv() => {},
        }
    })
}

/// Ctrl-C alone where there are no Unix signals.
#[cfg(not(unix))]
fn shutdown_signal() -> std::io::Result<impl std::future::Future<Output = ()>> {
    Ok(async {
        let _ = tokio::signal::ctrl_c().await;
    })
}

fn router(state: Arc<AppState>) -> Router {
    Router::new()
        .route("/api/plan", axum::routing::post(post_plan))
        .route("/api/scene", get(get_scene).post(post_scene))
        .route("/api/ws", get(websocket))
        .fallback(get(static_file))
        .layer(DefaultBodyLimit::max(MAX_MESSAGE_BYTES))
        .layer(axum::middleware::from_fn_with_state(state.clone(), check_host))
        .with_state(state)
}

/// Refuses a `Host` other than the loopback names when bound to loopback: a page elsewhere
/// cannot reach the server through a name that resolves to 127.0.0.1.
async fn check_host(
    State(state): State<Arc<AppState>>,
    request: axum::extract::Request,
    next: axum::middleware::Next,
) -> Response {
    if !state.hosts.is_empty() {
        let host = request.headers().get(header::HOST).and_then(|h| h.to_str().ok()).unwrap_or("");
        if !state.hosts.iter().any(|h| h == host) {
            return error(StatusCode::FORBIDDEN, format!("host {host:?} is not served here"));
        }
    }
    next.run(request).await
}

fn error(status: StatusCode, message: impl Into<String>) -> Response {
    (status, axum::Json(json!({ "error": message.into() }))).into_response()
}

fn json_response(body: String) -> Response {
    ([(header::CONTENT_TYPE, HeaderValue::from_static("application/json"))], body).into_response()
}

async fn static_file(uri: Uri) -> Response {
    match assets::get(uri.path()) {
        Some(a) => (
            [
                (header::CONTENT_TYPE, HeaderValue::from_static(a.mime)),
                (header::CACHE_CONTROL, HeaderValue::from_static("no-cache")),
                (header::X_CONTENT_TYPE_OPTIONS, HeaderValue::from_static("nosniff")),
                (header::CONTENT_SECURITY_POLICY, HeaderValue::from_static(assets::CSP)),
            ],
            a.bytes,
        )
            .into_response(),
        None => error(StatusCode::NOT_FOUND, format!("{} is not a file of this app", uri.path())),
    }
}

/// Runs `f` on a blocking thread; a panic there answers HTTP 500 and the server goes on.
async fn blocking<T: Send + 'static>(f: impl FnOnce() -> T + Send + 'static) -> Result<T, Response> {
    tokio::task::spawn_blocking(f)
        .await
        .map_err(|_| error(StatusCode::INTERNAL_SERVER_ERROR, "internal error: the request failed"))
}

fn body_text(body: &Bytes) -> Result<String, Response> {
    String::from_utf8(body.to_vec())
        .map_err(|e| error(StatusCode::BAD_REQUEST, format!("the body is not UTF-8: {e}")))
}

/// `POST /api/plan[?simulate=true]`: a scene TOML body → the summary document.
async fn post_plan(State(state): State<Arc<AppState>>, RawQuery(query): RawQuery, body: Bytes) -> Response {
    let mut simulate = false;
    for pair in query.as_deref().unwrap_or("").split('&').filter(|p| !p.is_empty()) {
        match pair {
            "simulate=true" | "simulate=1" | "simulate" => simulate = true,
            "simulate=false" | "simulate=0" => simulate = false,
            other => {
                return error(
                    StatusCode::BAD_REQUEST,
                    format!("unknown query parameter {other:?}: only simulate=true|false"),
                );
            }
        }
    }
    let text = match body_text(&body) {
        Ok(t) => t,
        Err(r) => return r,
    };
    let answer = blocking(move || -> Result<String, String> {
        let rs = scene_from(&text, None, "<request body>", &state.options.base_dir)?;
        let prepared = state.cache.prepared(&rs.scene)?;
        let replanned = crate::replan(&rs.scene, &prepared, simulate).map_err(|e| e.to_string())?;
        serde_json::to_string_pretty(&replanned.summary).map_err(|e| e.to_string())
    })
    .await;
    match answer {
        Ok(Ok(body)) => json_response(body),
        Ok(Err(e)) => error(StatusCode::BAD_REQUEST, e),
        Err(r) => r,
    }
}

/// `GET /api/scene`: the served scene, as text and as the page edits it.
async fn get_scene(State(state): State<Arc<AppState>>) -> Response {
    let o = &state.options;
    match scene_from(&o.scene_toml, None, &o.scene_name, &o.base_dir) {
        Ok(rs) => axum::Json(json!({ "name": o.scene_name, "toml": rs.toml, "scene": rs.to_json() }))
            .into_response(),
        Err(e) => error(StatusCode::BAD_REQUEST, e),
    }
}

/// `POST /api/scene`: a scene file to load, validated.
async fn post_scene(State(state): State<Arc<AppState>>, body: Bytes) -> Response {
    let text = match body_text(&body) {
        Ok(t) => t,
        Err(r) => return r,
    };
    let r = blocking(move || scene_from(&text, None, PAGE_SCENE_NAME, &state.options.base_dir)).await;
    match r {
        Ok(Ok(rs)) => axum::Json(json!({ "name": PAGE_SCENE_NAME, "toml": rs.toml, "scene": rs.to_json() }))
            .into_response(),
        Ok(Err(e)) => error(StatusCode::BAD_REQUEST, e),
        Err(r) => r,
    }
}

/// `GET /api/ws`: the live session.
async fn websocket(State(state): State<Arc<AppState>>, headers: HeaderMap, ws: WebSocketUpgrade) -> Response {
    if let Some(origin) = headers.get(header::ORIGIN).and_then(|o| o.to_str().ok()) {
        let host = headers.get(header::HOST).and_then(|h| h.to_str().ok()).unwrap_or("");
        if origin != format!("http://{host}") {
            return error(StatusCode::FORBIDDEN, format!("origin {origin:?} may not open a session"));
        }
    }
    ws.max_message_size(MAX_MESSAGE_BYTES)
        .max_frame_size(MAX_MESSAGE_BYTES)
        .on_upgrade(move |socket| session(socket, state))
}

/// One page's session. Plan requests are answered newest first: a plan request that arrives
/// while another is computed replaces any plan request still waiting, which is then never
/// computed (the page also drops answers older than the newest it has shown). Other requests
/// are answered in order.
async fn session(mut socket: WebSocket, state: Arc<AppState>) {
    let mut shutdown = state.shutdown.clone();
    let mut waiting_plan: Option<ClientMessage> = None;
    let mut waiting: VecDeque<ClientMessage> = VecDeque::new();
    let mut running: Option<tokio::task::JoinHandle<String>> = None;
    loop {
        if running.is_none() {
            let next = waiting.pop_front().or_else(|| waiting_plan.take());
            if let Some(m) = next {
                let st = state.clone();
                running = Some(tokio::task::spawn_blocking(move || handle(&st, m)));
            }
        }
        tokio::select! {
            msg = socket.recv() => match msg {
                Some(Ok(Message::Text(text))) => match protocol::decode(text.as_str()) {
                    Ok(m @ ClientMessage::Plan(_)) => waiting_plan = Some(m),
                    Ok(m) => waiting.push_back(m),
                    Err(e) => {
                        let id = serde_json::from_str::<Json>(text.as_str()).ok().and_then(|v| v.get("id").and_then(Json::as_u64));
                        let reply = json!({ "id": id, "op": "error", "ok": false, "error": e }).to_string();
                        if socket.send(Message::Text(reply.into())).await.is_err() {
                            break;
                        }
                    }
                },
                Some(Ok(Message::Binary(_))) => {
                    let reply = json!({ "id": null, "op": "error", "ok": false, "error": "bad message: binary messages are not used" }).to_string();
                    if socket.send(Message::Text(reply.into())).await.is_err() {
                        break;
                    }
                }
                Some(Ok(Message::Close(_)) | Err(_)) | None => break,
                Some(Ok(_)) => {}
            },
            done = async {
                match running.as_mut() {
                    Some(h) => h.await,
                    None => std::future::pending().await,
                }
            } => {
                running = None;
                let reply = done.unwrap_or_else(|_| json!({ "id": null, "op": "error", "ok": false, "error": "internal error: the request failed" }).to_string());
                if socket.send(Message::Text(reply.into())).await.is_err() {
                    break;
                }
            },
            _ = shutdown.changed() => {
                let _ = socket.send(Message::Close(None)).await;
                break;
            }
        }
    }
}

/// Answers one message (on a blocking thread) as a JSON text.
fn handle(state: &AppState, message: ClientMessage) -> String {
    let t = Instant::now();
    let id = message.id();
    let o = &state.options;
    let scene_for = |c: &protocol::Common| match &c.base {
        Some(base) => scene_from(base, c.patch.as_ref(), PAGE_SCENE_NAME, &o.base_dir),
        None => scene_from(&o.scene_toml, c.patch.as_ref(), PAGE_SCENE_NAME, &o.base_dir),
    };
    let (op, result): (&str, Result<Json, (String, Json)>) = match message {
        ClientMessage::Plan(p) => (
            "plan",
            (|| {
                let rs = scene_for(&p.common).map_err(|e| (e, Json::Null))?;
                let (rs, picked) = match &p.pick {
                    Some(pick) => {
                        let (rs, q) = rs
                            .apply_pick(pick, PAGE_SCENE_NAME, &o.base_dir)
                            .map_err(|e| (e, json!({ "query": pick.query, "end": pick.end_name() })))?;
                        (rs, Some(q.to_array()))
                    }
                    None => (rs, None),
                };
                let json_scene = rs.to_json();
                let a = plan_answer(
                    &state.cache,
                    &rs.scene,
                    json_scene,
                    p.simulate,
                    p.roadmap,
                    p.have_cspace.as_deref(),
                )
                .map_err(|e| (e, Json::Null))?;
                let mut v = serde_json::to_value(&a).map_err(|e| (e.to_string(), Json::Null))?;
                v["picked_rad"] = json!(picked);
                Ok(v)
            })(),
        ),
        ClientMessage::Ik(r) => (
            "ik",
            (|| {
                let rs = scene_for(&r.common).map_err(|e| (e, Json::Null))?;
                if r.xy_m.len() > 64 {
                    return Err(("ik: at most 64 points".to_string(), Json::Null));
                }
                let mut joints = Vec::with_capacity(r.xy_m.len());
                for (k, [x, y]) in r.xy_m.iter().copied().enumerate() {
                    if !(x.is_finite() && y.is_finite()) {
                        return Err((format!("ik: point {k} must be finite"), json!({ "point": k })));
                    }
                    let q = rs.scene.arm.ik_elbow(twolink_kin::Point2::new(x, y), r.elbow).map_err(|e| {
                        (format!("point {k} ({x:.3}, {y:.3}) m is unreachable: {e}"), json!({ "point": k }))
                    })?;
                    joints.push(q.to_array());
                }
                Ok(json!({ "joints_rad": joints }))
            })(),
        ),
        ClientMessage::Export(c) => {
            ("export", scene_for(&c).map(|rs| json!({ "toml": rs.toml })).map_err(|e| (e, Json::Null)))
        }
        ClientMessage::Load(l) => (
            "load",
            scene_from(&l.text, None, PAGE_SCENE_NAME, &o.base_dir)
                .map(|rs| json!({ "name": PAGE_SCENE_NAME, "toml": rs.toml, "scene": rs.to_json() }))
                .map_err(|e| (e, Json::Null)),
        ),
    };
    let elapsed_ms = t.elapsed().as_secs_f64() * 1e3;
    match result {
        Ok(mut v) => {
            v["id"] = json!(id);
            v["op"] = json!(op);
            v["ok"] = json!(true);
            v["server_ms"] = json!(elapsed_ms);
            v.to_string()
        }
        Err((e, at)) => {
            json!({ "id": id, "op": op, "ok": false, "error": e, "at": at, "server_ms": elapsed_ms })
                .to_string()
        }
    }
}

/// Writes the URL line for the binary: the first line on stdout, flushed.
pub fn print_url(url: &str) {
    let mut out = std::io::stdout().lock();
    let _ = writeln!(out, "{url}");
    let _ = out.flush();
}
