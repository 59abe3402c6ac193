//! `report.html` opened the way a reader opens it: in headless Chromium,
//! driven over the DevTools protocol (tungstenite): no console error or
//! exception, every plot rendered at a non-zero size once its scenario is
//! unfolded, every internal link resolving to one element, the verdict
//! table's filter and sort working. Chromium is `$MONODRIVE_CHROMIUM`, else
//! `chromium` on the PATH; without one the test says so and passes, except
//! under CI (`CI` set), where it fails. `MONODRIVE_REPORT_HTML=FILE` checks
//! that page instead of a fresh small run's (the main job's: `out/report.html`).

use std::collections::BTreeMap;
use std::io::{BufRead, BufReader};
use std::net::TcpStream;
use std::path::{Path, PathBuf};
use std::process::{Command, Stdio};
use std::time::{Duration, Instant};
use tungstenite::stream::MaybeTlsStream;
use tungstenite::{Message, WebSocket};

/// What the page reports about itself once every `<details>` is open.
const AUDIT: &str = r##"(() => {
  for (const d of document.querySelectorAll("details")) d.open = true;
  const plots = Array.from(document.querySelectorAll("figure.plot svg"));
  const zero = plots.filter((s) => { const r = s.getBoundingClientRect(); return !(r.width > 0 && r.height > 0); })
    .map((s) => s.parentElement.title);
  const links = Array.from(document.querySelectorAll('a[href^="#"]'));
  const broken = links.map((a) => decodeURIComponent(a.getAttribute("href").slice(1)))
    .filter((id) => document.querySelectorAll('[id="' + CSS.escape(id) + '"]').length !== 1);
  const ids = Array.from(document.querySelectorAll("[id]")).map((e) => e.id);
  const repeated = ids.filter((id, i) => ids.indexOf(id) !== i);
  const images = Array.from(document.querySelectorAll("img")).map((i) => i.src);
  const external = Array.from(document.querySelectorAll("[src], link[href]"))
    .map((e) => e.getAttribute("src") || e.getAttribute("href"));
  const rows = () => Array.from(document.querySelectorAll("#verdict-table tbody tr"));
  const visible = () => rows().filter((r) => !r.hidden);
  const counts = {};
  for (const f of ["FAIL", "unexpected", "all"]) {
    document.querySelector('[data-filter="' + f + '"]').click();
    counts[f] = visible().length;
  }
  const fails = rows().filter((r) => r.dataset.verdict === "FAIL").length;
  const unexpected = rows().filter((r) => r.dataset.expected === "false").length;
  const header = document.querySelector("#verdict-table thead th:nth-child(4)");
  header.click(); header.click();
  const column = rows().map((r) => r.cells[3].textContent);
  const descending = column.every((v, i) => i === 0 || column[i - 1].localeCompare(v, undefined, { numeric: true }) >= 0);
  return { plots: plots.length, zero, links: links.length, broken, repeated, images, external,
           rows: rows().length, counts, fails, unexpected, descending,
           contents: document.querySelectorAll("nav#contents a").length };
})()"##;

/// Chromium, when there is one.
fn chromium() -> Option<PathBuf> {
    if let Some(path) = std::env::var_os("MONODRIVE_CHROMIUM") {
        return Some(PathBuf::from(path));
    }
    let path = std::env::var_os("PATH")?;
    std::env::split_paths(&path)
        .map(|d| d.join("chromium"))
        .find(|p| p.is_file())
}

/// A DevTools session with one page.
struct DevTools {
    socket: WebSocket<MaybeTlsStream<TcpStream>>,
    session: String,
    next_id: u64,
    /// Console errors, exceptions and error log entries seen so far.
    errors: Vec<String>,
    loaded: bool,
}

impl DevTools {
    /// Sends `method` (to the page's session unless `browser`) and waits for its result.
    fn call(
        &mut self,
        method: &str,
        params: serde_json::Value,
        browser: bool,
    ) -> serde_json::Value {
        self.next_id += 1;
        let mut message =
            serde_json::json!({"id": self.next_id, "method": method, "params": params});
        if !browser {
            message["sessionId"] = self.session.clone().into();
        }
        self.socket
            .send(Message::text(message.to_string()))
            .unwrap();
        loop {
            let reply = self.read();
            if reply["id"] == self.next_id {
                assert!(reply.get("error").is_none(), "{method}: {reply}");
                return reply["result"].clone();
            }
        }
    }

    /// The next message, noting errors and the page's load.
    fn read(&mut self) -> serde_json::Value {
        let text = match self.socket.read().unwrap() {
            Message::Text(t) => t.to_string(),
            other => panic!("unexpected DevTools frame {other:?}"),
        };
        let message: serde_json::Value = serde_json::from_str(&text).unwrap();
        let params = &message["params"];
        match message["method"].as_str() {
            Some("Runtime.exceptionThrown") => self.errors.push(params.to_string()),
            Some("Runtime.consoleAPICalled") if params["type"] == "error" => {
                self.errors.push(params["args"].to_string())
            }
            Some("Log.entryAdded") if params["entry"]["level"] == "error" => {
                self.errors.push(params["entry"].to_string())
            }
            Some("Page.loadEventFired") => self.loaded = true,
            _ => {}
        }
        message
    }
}

/// Opens `page` in `chromium` and returns the audit's result and the errors seen.
fn audit(chromium: &Path, page: &Path) -> (serde_json::Value, Vec<String>) {
    let profile = std::env::temp_dir().join(format!("monodrive-chromium-{}", std::process::id()));
    let mut browser = Command::new(chromium)
        .args([
            "--headless=new",
            "--no-sandbox",
            "--disable-gpu",
            "--remote-debugging-port=0",
        ])
        .arg(format!("--user-data-dir={}", profile.display()))
        .arg("about:blank")
        .stdout(Stdio::null())
        .stderr(Stdio::piped())
        .spawn()
        .unwrap();
    let mut stderr = BufReader::new(browser.stderr.take().unwrap());
    let url = loop {
        let mut line = String::new();
        assert!(stderr.read_line(&mut line).unwrap() > 0, "chromium exited");
        if let Some(at) = line.find("ws://") {
            break line[at..].trim().to_string();
        }
    };
    std::thread::spawn(move || std::io::copy(&mut stderr, &mut std::io::sink()));
    let (socket, _) = tungstenite::connect(&url).unwrap();
    let mut tools = DevTools {
        socket,
        session: String::new(),
        next_id: 0,
        errors: Vec::new(),
        loaded: false,
    };
    let target = tools.call(
        "Target.createTarget",
        serde_json::json!({"url": "about:blank"}),
        true,
    );
    let attached = tools.call(
        "Target.attachToTarget",
        serde_json::json!({"targetId": target["targetId"], "flatten": true}),
        true,
    );
    tools.session = attached["sessionId"].as_str().unwrap().to_string();
    for domain in ["Runtime.enable", "Log.enable", "Page.enable"] {
        tools.call(domain, serde_json::json!({}), false);
    }
    let url = format!("file://{}", page.canonicalize().unwrap().display());
    tools.call("Page.navigate", serde_json::json!({"url": url}), false);
    let deadline = Instant::now() + Duration::from_secs(120);
    while !tools.loaded {
        assert!(Instant::now() < deadline, "the page never loaded");
        tools.read();
    }
    let result = tools.call(
        "Runtime.evaluate",
        serde_json::json!({"expression": AUDIT, "returnByValue": true}),
        false,
    );
    let _ = tools.call("Browser.close", serde_json::json!({}), true);
    let _ = browser.wait();
    let _ = std::fs::remove_dir_all(&profile);
    assert!(
        result.get("exceptionDetails").is_none(),
        "the audit threw: {result}"
    );
    (result["result"]["value"].clone(), tools.errors)
}

/// A small run's `report.html`: a 2 × 2 × 2 grid (validity maps, findings)
/// and a claim not as expected, in a fresh `--out`.
fn small_report(out: &Path) -> PathBuf {
    let scenarios = out.join("scenarios");
    std::fs::create_dir_all(&scenarios).unwrap();
    for name in ["grid3.toml", "unexpected.toml"] {
        let from = Path::new(env!("CARGO_MANIFEST_DIR"))
            .join("tests/data/scenarios/good")
            .join(name);
        std::fs::copy(from, scenarios.join(name)).unwrap();
    }
    let status = Command::new(env!("CARGO_BIN_EXE_monodrive"))
        .args([
            "validate",
            "--quiet",
            "--phases",
            "1",
            "--no-logs",
            "--scenarios",
        ])
        .arg(scenarios.join("*.toml"))
        .arg("--out")
        .arg(out.join("out"))
        .stdout(Stdio::null())
        .status()
        .unwrap();
    assert_eq!(status.code(), Some(3), "one claim is not as expected");
    out.join("out/report.html")
}

#[test]
fn report_html_renders_in_chromium_with_every_plot_and_link_and_a_working_table() {
    let Some(chromium) = chromium() else {
        assert!(std::env::var_os("CI").is_none(), "no chromium under CI");
        eprintln!("report_html: no chromium (MONODRIVE_CHROMIUM or chromium on PATH); not checked");
        return;
    };
    let dir = std::env::temp_dir().join(format!("monodrive-html-{}", std::process::id()));
    let page = match std::env::var_os("MONODRIVE_REPORT_HTML") {
        Some(page) => PathBuf::from(page),
        None => small_report(&dir),
    };
    let (audit, errors) = audit(&chromium, &page);
    let _ = std::fs::remove_dir_all(&dir);
    assert!(errors.is_empty(), "console errors: {errors:?}");
    let n = |key: &str| audit[key].as_u64().unwrap();
    let empty = |key: &str| audit[key].as_array().unwrap().is_empty();
    assert!(n("plots") >= 8, "plots inlined: {audit}");
    assert!(empty("zero"), "plots with no size: {}", audit["zero"]);
    assert!(n("links") > n("rows"), "links: {audit}");
    assert!(
        empty("broken"),
        "links to no element, or to several: {}",
        audit["broken"]
    );
    assert!(empty("repeated"), "ids used twice: {}", audit["repeated"]);
    assert!(
        empty("images") && empty("external"),
        "nothing fetched: {audit}"
    );
    let counts: BTreeMap<String, u64> = serde_json::from_value(audit["counts"].clone()).unwrap();
    assert_eq!(counts["FAIL"], n("fails"), "the FAIL filter: {audit}");
    assert_eq!(counts["unexpected"], n("unexpected"), "{audit}");
    assert!(n("unexpected") >= 1 || std::env::var_os("MONODRIVE_REPORT_HTML").is_some());
    assert_eq!(counts["all"], n("rows"));
    assert_eq!(audit["descending"], true, "sorted by verdict: {audit}");
    assert!(n("contents") > 5, "the contents list: {audit}");
}
