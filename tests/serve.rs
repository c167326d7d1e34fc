//! `plan serve` from outside: the binary on a free port and its HTTP contract (SCENE.md), the
//! signals, the in-memory pipeline against `plan`'s own `summary.json`, and twenty concurrent
//! WebSocket sessions on loopback.

use std::io::{BufRead, BufReader, Read, Write};
use std::net::TcpStream;
use std::path::Path;
use std::process::{Child, Command, Stdio};
use std::time::Duration;

use serde_json::{Value, json};
use twolink::{Options, Prepared, Scene, Summary, plan, replan};

use crate::common::repo;

struct Server {
    child: Child,
    url: String,
    addr: String,
}

impl Server {
    fn start(args: &[&str]) -> Server {
        let mut child = Command::new(env!("CARGO_BIN_EXE_plan"))
            .arg("serve")
            .args(args)
            .current_dir(repo())
            .stdout(Stdio::piped())
            .stderr(Stdio::piped())
            .spawn()
            .expect("plan serve starts");
        let mut line = String::new();
        BufReader::new(child.stdout.take().expect("stdout")).read_line(&mut line).expect("the URL line");
        let url = line.trim_end().to_string();
        let addr = url.trim_start_matches("http://").trim_end_matches('/').to_string();
        Server { child, url, addr }
    }

    fn signal(mut self, sig: &str) -> std::process::ExitStatus {
        let pid = self.child.id().to_string();
        assert!(Command::new("kill").args([sig, &pid]).status().expect("kill runs").success());
        for _ in 0..100 {
            if let Some(status) = self.child.try_wait().expect("wait") {
                return status;
            }
            std::thread::sleep(Duration::from_millis(50));
        }
        let _ = self.child.kill();
        panic!("plan serve did not exit on {sig}");
    }
}

impl Drop for Server {
    fn drop(&mut self) {
        let _ = self.child.kill();
        let _ = self.child.wait();
    }
}

/// One HTTP/1.1 request with `Connection: close`; returns the status and the body.
fn http(addr: &str, method: &str, path: &str, host: Option<&str>, body: &[u8]) -> (u16, String) {
    let mut s = TcpStream::connect(addr).expect("connects");
    s.set_read_timeout(Some(Duration::from_secs(120))).expect("timeout");
    let head = format!(
        "{method} {path} HTTP/1.1\r\nHost: {}\r\nConnection: close\r\nContent-Length: {}\r\n\r\n",
        host.unwrap_or(addr),
        body.len()
    );
    s.write_all(head.as_bytes()).expect("writes");
    let _ = s.write_all(body);
    let mut raw = Vec::new();
    let _ = s.read_to_end(&mut raw);
    let text = String::from_utf8_lossy(&raw).into_owned();
    let status = text.split(' ').nth(1).and_then(|c| c.parse().ok()).unwrap_or(0);
    let body = text.split_once("\r\n\r\n").map(|(_, b)| b.to_string()).unwrap_or_default();
    (status, body)
}

fn error_of(body: &str) -> String {
    let v: Value = serde_json::from_str(body).unwrap_or_else(|e| panic!("not JSON ({e}): {body}"));
    v["error"].as_str().unwrap_or_else(|| panic!("no error field: {body}")).to_string()
}

#[test]
fn plan_serve_keeps_its_http_contract() {
    let server = Server::start(&["--port", "0"]);
    assert!(server.url.starts_with("http://127.0.0.1:") && server.url.ends_with('/'), "{}", server.url);
    let port: u16 = server.addr.rsplit(':').next().and_then(|p| p.parse().ok()).expect("a port");
    assert_ne!(port, 0);
    let a = server.addr.clone();

    let (status, page) = http(&a, "GET", "/", None, b"");
    assert_eq!(status, 200);
    assert!(page.contains("<canvas id=\"workspace\""), "{page}");
    for asset in ["/app.js", "/geom.js", "/session.js", "/draw.js", "/style.css", "/favicon.svg"] {
        assert_eq!(http(&a, "GET", asset, None, b"").0, 200, "{asset}");
    }
    for outside in ["/../Cargo.toml", "/%2e%2e/Cargo.toml", "/src/lib.rs", "/web/app.js", "/index.html/.."] {
        let (status, body) = http(&a, "GET", outside, None, b"");
        assert!(status == 404 || status == 400, "{outside}: {status}");
        assert!(!body.contains("[package]") && !body.contains("pub mod"), "{outside}");
    }

    // POST /api/plan: the summary document, no simulation unless asked
    let scene_text = std::fs::read_to_string(repo().join("scenes/lab_bottle.toml")).unwrap();
    let (status, body) = http(&a, "POST", "/api/plan", None, scene_text.as_bytes());
    assert_eq!(status, 200, "{body}");
    let served: Summary = serde_json::from_str(&body).expect("the summary document");
    let scene = Scene::default_scene();
    let local = replan(&scene, &Prepared::new(&scene).unwrap(), false).unwrap().summary;
    assert!(served.queries[0].found && served.queries[0].run.is_none());
    assert_eq!(served.queries[0].waypoints_rad, local.queries[0].waypoints_rad);
    assert_eq!(served.cspace, local.cspace);
    let (status, body) = http(&a, "POST", "/api/plan?simulate=true", None, scene_text.as_bytes());
    assert_eq!(status, 200, "{body}");
    let simulated: Summary = serde_json::from_str(&body).unwrap();
    let run = simulated.queries[0].run.as_ref().expect("simulated");
    assert_eq!(run.plant, twolink::sim::PlantPreset::Lab);
    assert!(!run.collided);

    // invalid input: 400 with the CLI's line (the file named as the request body)
    let bad = "[arm]\nlink_lengths_m = [0.5, -0.4]\n";
    let (status, body) = http(&a, "POST", "/api/plan", None, bad.as_bytes());
    assert_eq!(status, 400);
    let err = error_of(&body);
    assert_eq!(err, "<request body>:2:24: arm.link_lengths_m[1] = -0.4 is out of range: must be positive");
    let dir = tempfile::tempdir().unwrap();
    std::fs::write(dir.path().join("bad.toml"), bad).unwrap();
    let cli = Command::new(env!("CARGO_BIN_EXE_plan"))
        .args(["bad.toml", "--out", "out"])
        .current_dir(dir.path())
        .output()
        .unwrap();
    assert_eq!(cli.status.code(), Some(2));
    let cli_line = String::from_utf8(cli.stderr).unwrap();
    assert_eq!(cli_line.trim_end(), format!("error: {}", err.replace("<request body>", "bad.toml")));
    for (body, want) in [
        (&b"name = \"x\"\nnodes = \n"[..], "<request body>:2:"),
        (&b"[cspace]\nresolution_deg = 0.001\n"[..], "cspace.resolution_deg"),
        (&b"\xff\xfe"[..], "the body is not UTF-8"),
    ] {
        let (status, body) = http(&a, "POST", "/api/plan", None, body);
        assert_eq!(status, 400, "{body}");
        let err = error_of(&body);
        assert!(err.contains(want) && !err.contains('\n'), "{err}");
    }
    let (status, body) = http(&a, "POST", "/api/plan?simulate=yes", None, scene_text.as_bytes());
    assert_eq!(status, 400);
    assert!(error_of(&body).contains("simulate"));
    // a body beyond the limit is refused, and nothing breaks
    let (status, _) = http(&a, "POST", "/api/plan", None, &vec![b'#'; 2 << 20]);
    assert_eq!(status, 413);
    // another name for the address (DNS rebinding) is refused
    let (status, body) = http(&a, "GET", "/", Some("evil.example:80"), b"");
    assert_eq!(status, 403, "{body}");

    // the server went on serving through all of that
    let (status, _) = http(&a, "POST", "/api/plan", None, scene_text.as_bytes());
    assert_eq!(status, 200);
    assert_eq!(server.signal("-TERM").code(), Some(0));
}

#[test]
fn plan_serve_exits_0_on_sigint_and_warns_beyond_loopback() {
    let server = Server::start(&["--port", "0"]);
    assert_eq!(server.signal("-INT").code(), Some(0));

    let mut server = Server::start(&["--port", "0", "--host", "0.0.0.0"]);
    assert!(server.url.starts_with("http://0.0.0.0:"), "{}", server.url);
    let mut stderr = server.child.stderr.take().unwrap();
    assert_eq!(server.signal("-TERM").code(), Some(0));
    let mut text = String::new();
    stderr.read_to_string(&mut text).unwrap();
    assert!(text.contains("warning") && text.contains("no authentication"), "{text}");

    // an invalid scene is an input error before anything is bound
    let out = Command::new(env!("CARGO_BIN_EXE_plan"))
        .args(["serve", "scenes/does-not-exist.toml", "--port", "0"])
        .current_dir(repo())
        .output()
        .unwrap();
    assert_eq!(out.status.code(), Some(2));
    assert!(out.stdout.is_empty());
}

fn zero_timing(mut s: Summary) -> Summary {
    s.timing_ms = twolink::Timing::default();
    s.files.clear();
    for q in &mut s.queries {
        q.plan_ms = 0.0;
    }
    s
}

/// The in-memory pipeline of `plan serve` gives `plan`'s summary.json, timings and the file
/// list aside (with and without the closed-loop run, whose log it does not write).
#[test]
fn the_in_memory_summary_is_plans_summary_json() {
    for (file, simulate) in [("scenes/lab_bottle.toml", true), ("scenes/shapes.toml", false)] {
        let scene = Scene::from_toml(repo().join(file)).unwrap();
        let dir = tempfile::tempdir().unwrap();
        let options = Options { simulate, figures: false, ..Options::default() };
        let written = plan(&scene, dir.path(), &options, &mut ()).unwrap();
        let (from_file, _) = crate::common::summary(dir.path());
        assert_eq!(from_file, written);
        let prepared = Prepared::new(&scene).unwrap();
        let memory = replan(&scene, &prepared, simulate).unwrap();
        assert!(memory.summary.files.is_empty());
        assert_eq!(zero_timing(memory.summary.clone()), zero_timing(from_file), "{file}");
        // a second run on the same preparation answers the same (the roadmap is not consumed)
        let again = replan(&scene, &prepared, false).unwrap();
        for (a, b) in again.summary.queries.iter().zip(&memory.summary.queries) {
            assert_eq!(a.waypoints_rad, b.waypoints_rad);
        }
        assert!(!Path::new(&dir.path().join("run_0.mcap")).exists() || simulate);
    }
}

/// Twenty sessions at once, each dragging its goal through ten picks as fast as it can send:
/// every session's last answer is its last request, planned; no error anywhere.
#[test]
fn twenty_concurrent_sessions_are_served() {
    use tokio_tungstenite::tungstenite::Message;
    let server = Server::start(&["--port", "0"]);
    let url = format!("ws://{}/api/ws", server.addr);
    let rt = tokio::runtime::Builder::new_multi_thread().enable_all().build().unwrap();
    rt.block_on(async move {
        use futures_util::{SinkExt, StreamExt};
        let mut tasks = Vec::new();
        for session in 0..20u64 {
            let url = url.clone();
            tasks.push(tokio::spawn(async move {
                let (mut ws, _) = tokio_tungstenite::connect_async(&url).await.expect("connects");
                let mut last = 0;
                for k in 0..10u64 {
                    let a = 0.6 + 0.15 * ((session * 10 + k) as f64 / 200.0);
                    let id = k + 1;
                    let msg = json!({ "op": "plan", "id": id, "pick": { "query": 0, "end": "goal",
                        "xy_m": [0.55 * a.cos(), 0.55 * a.sin()], "elbow": "up" } });
                    ws.send(Message::text(msg.to_string())).await.expect("sends");
                    last = id;
                }
                let mut answers = 0;
                loop {
                    let m = ws.next().await.expect("an answer").expect("a message");
                    let Message::Text(text) = m else { continue };
                    let v: Value = serde_json::from_str(text.as_str()).unwrap();
                    assert_eq!(v["ok"], json!(true), "{v}");
                    assert_eq!(v["op"], json!("plan"));
                    answers += 1;
                    let q = &v["summary"]["queries"][0];
                    assert!(q["found"].as_bool().unwrap() || q["reason"].is_string());
                    if v["id"] == json!(last) {
                        break;
                    }
                }
                // newest wins: requests that were overtaken while waiting are never computed
                assert!((1..=10).contains(&answers));
                answers
            }));
        }
        let mut total = 0;
        for t in tasks {
            total += t.await.expect("the session ran");
        }
        assert!(total >= 20);
    });
    assert_eq!(server.signal("-TERM").code(), Some(0));
}
