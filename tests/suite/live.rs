//! `sim --live`: a Foxglove WebSocket client (tungstenite, speaking the
//! `foxglove.sdk.v1` subprotocol) subscribes to every channel the
//! server advertises and decodes every message with its advertised schema;
//! the topics it hears are the log's; a stalled client does not slow the run.

use super::shards::monodrive;
use base64::Engine as _;
use monodrive::recording::inspect::{decode, summarise};
use std::collections::{BTreeMap, BTreeSet};
use std::io::{BufRead, BufReader};
use std::net::{SocketAddr, TcpStream};
use std::process::{Child, Command, Stdio};
use std::time::{Duration, Instant};
use tungstenite::client::IntoClientRequest;
use tungstenite::{Message, WebSocket};

/// Starts `monodrive sim ARGS… --live 127.0.0.1:0` and returns it with the
/// port it serves on (read from its stderr's `live: serving on …` line) and
/// the rest of its stderr, once it exits.
fn start_live_sim(args: &[&str]) -> (Child, u16, std::thread::JoinHandle<String>) {
    start_live(&[&["sim"], args].concat())
}

/// Starts `monodrive ARGS… --live 127.0.0.1:0`, as [`start_live_sim`].
fn start_live(args: &[&str]) -> (Child, u16, std::thread::JoinHandle<String>) {
    let mut child = Command::new(env!("CARGO_BIN_EXE_monodrive"))
        .args(args)
        .args(["--live", "127.0.0.1:0"])
        .current_dir(env!("CARGO_MANIFEST_DIR"))
        .stdout(Stdio::null())
        .stderr(Stdio::piped())
        .spawn()
        .unwrap();
    let mut stderr = BufReader::new(child.stderr.take().unwrap());
    let mut line = String::new();
    stderr.read_line(&mut line).unwrap();
    let port = line
        .split("ws://127.0.0.1:")
        .nth(1)
        .and_then(|rest| rest.split_whitespace().next())
        .and_then(|p| p.parse().ok())
        .unwrap_or_else(|| panic!("no port in {line:?}"));
    // Keep draining stderr so the child never blocks on it.
    let rest = std::thread::spawn(move || {
        let mut rest = String::new();
        std::io::Read::read_to_string(&mut stderr, &mut rest).unwrap();
        rest
    });
    (child, port, rest)
}

/// The simulated span the `live:` line at the end says was streamed \[s\].
fn streamed_span(stderr: &str) -> f64 {
    let span = stderr
        .split("(t = ")
        .nth(1)
        .and_then(|r| r.split(" s)").next())
        .unwrap_or_else(|| panic!("no span in {stderr:?}"));
    let (a, b) = span.split_once(" … ").unwrap();
    b.parse::<f64>().unwrap() - a.parse::<f64>().unwrap()
}

/// A client connected over `stream`, with the Foxglove subprotocol.
fn connect(stream: TcpStream, port: u16) -> WebSocket<TcpStream> {
    let mut request = format!("ws://127.0.0.1:{port}")
        .into_client_request()
        .unwrap();
    request
        .headers_mut()
        .insert("Sec-WebSocket-Protocol", "foxglove.sdk.v1".parse().unwrap());
    let (socket, response) = tungstenite::client(request, stream).unwrap();
    assert_eq!(
        response.headers()["Sec-WebSocket-Protocol"],
        "foxglove.sdk.v1"
    );
    socket
}

/// An advertised channel: topic, message encoding and schema.
struct Advertised {
    topic: String,
    encoding: String,
    schema: mcap::Schema<'static>,
}

/// Subscribes to each channel of an `advertise` message not yet subscribed
/// (subscription id = channel id), recording it in `channels`.
fn subscribe_all(
    socket: &mut WebSocket<TcpStream>,
    advertise: &serde_json::Value,
    channels: &mut BTreeMap<u64, Advertised>,
) {
    let mut subscriptions = Vec::new();
    for c in advertise["channels"].as_array().unwrap() {
        let id = c["id"].as_u64().unwrap();
        let data = match c["schemaEncoding"].as_str() {
            Some("protobuf") => base64::engine::general_purpose::STANDARD
                .decode(c["schema"].as_str().unwrap())
                .unwrap(),
            _ => c["schema"].as_str().unwrap().as_bytes().to_vec(),
        };
        let schema = mcap::Schema {
            id: 0,
            name: c["schemaName"].as_str().unwrap().to_string(),
            encoding: c["schemaEncoding"].as_str().unwrap_or("").to_string(),
            data: data.into(),
        };
        let advertised = Advertised {
            topic: c["topic"].as_str().unwrap().to_string(),
            encoding: c["encoding"].as_str().unwrap().to_string(),
            schema,
        };
        if channels.insert(id, advertised).is_none() {
            subscriptions.push(serde_json::json!({"id": id, "channelId": id}));
        }
    }
    let subscribe = serde_json::json!({"op": "subscribe", "subscriptions": subscriptions});
    socket.send(Message::text(subscribe.to_string())).unwrap();
}

/// What a client heard until the server closed.
#[derive(Default)]
struct Heard {
    /// The jobs `/live/status` named, in order.
    jobs: Vec<String>,
    /// Decoded messages per topic.
    decoded: BTreeMap<String, u64>,
    /// Server time broadcasts \[ns\], in order.
    times: Vec<u64>,
    /// The first message's log time per topic \[ns\].
    first: BTreeMap<String, u64>,
}

/// Reads until the server closes: subscribes to every advertised channel,
/// decodes every message (opcode 1) with its channel's schema.
fn listen(socket: &mut WebSocket<TcpStream>) -> Heard {
    let mut channels = BTreeMap::new();
    let mut heard = Heard::default();
    loop {
        let message = match socket.read() {
            Ok(m) => m,
            Err(_) => return heard,
        };
        match message {
            Message::Text(text) => {
                let json: serde_json::Value = serde_json::from_str(&text).unwrap();
                if json["op"] == "advertise" {
                    subscribe_all(socket, &json, &mut channels);
                }
            }
            Message::Binary(bytes) => match bytes[0] {
                1 => {
                    let id = u32::from_le_bytes(bytes[1..5].try_into().unwrap()) as u64;
                    let time = u64::from_le_bytes(bytes[5..13].try_into().unwrap());
                    let c = &channels[&id];
                    let decoded = decode(&c.schema, &c.encoding, &bytes[13..]);
                    assert!(decoded.is_ok(), "{}: {decoded:?}", c.topic);
                    if c.topic == "/live/status" {
                        let status = decoded.unwrap().unwrap();
                        let job = status.get_field_by_name("job").unwrap();
                        heard.jobs.push(job.as_str().unwrap().to_string());
                    }
                    *heard.decoded.entry(c.topic.clone()).or_default() += 1;
                    heard.first.entry(c.topic.clone()).or_insert(time);
                }
                2 => heard
                    .times
                    .push(u64::from_le_bytes(bytes[1..9].try_into().unwrap())),
                op => panic!("unexpected binary opcode {op}"),
            },
            Message::Close(_) => return heard,
            _ => {}
        }
    }
}

#[test]
fn a_live_sim_streams_every_topic_of_its_log_each_message_decoded_with_its_schema() {
    let log = std::env::temp_dir().join(format!("monodrive-live-{}.mcap", std::process::id()));
    let (mut child, port, _) = start_live_sim(&[
        "--duration",
        "1.5",
        "--d",
        "0.2",
        "--alpha-rate",
        "0.5",
        "--live-rate",
        "1",
        "--log",
        log.to_str().unwrap(),
    ]);
    // Join a little after the start: the static topics must still arrive.
    std::thread::sleep(Duration::from_millis(700));
    let stream = TcpStream::connect(SocketAddr::from(([127, 0, 0, 1], port))).unwrap();
    let mut socket = connect(stream, port);
    let heard = listen(&mut socket);
    assert!(child.wait().unwrap().success());
    let summary = summarise(&log).unwrap();
    std::fs::remove_file(&log).unwrap();
    let logged: BTreeSet<String> = summary
        .topics
        .iter()
        .filter(|t| t.messages > 0)
        .map(|t| t.topic.clone())
        .collect();
    let mut live: BTreeSet<String> = heard.decoded.keys().cloned().collect();
    assert!(live.remove("/live/status"), "the status topic: {live:?}");
    assert_eq!(live, logged, "the live topics are the log's");
    for statics in ["/robot_description", "/multibody/scene", "/paths"] {
        assert!(
            heard.decoded[statics] >= 1,
            "{statics} sent to a late client"
        );
    }
    // Every sample's state, from joining to the end: the log has them all.
    let logged_states = summary
        .topics
        .iter()
        .find(|t| t.topic == "/multibody/state");
    let states = heard.decoded["/multibody/state"];
    assert!(
        states > 50 && states <= logged_states.unwrap().messages,
        "{states} states"
    );
    // The server's clock is simulated time, and it only moves forward.
    assert!(heard.times.windows(2).all(|w| w[0] <= w[1]));
    let span = (heard.times.last().unwrap() - heard.times[0]) as f64 * 1e-9;
    assert!(span > 1.0, "clock spans {span} s");
}

#[test]
fn a_stalled_client_does_not_slow_a_paced_run() {
    // Paced at 0.5× real time, the run's wall time is twice its simulated
    // time; a client that subscribes to everything and then reads nothing
    // through a 4 KiB receive buffer must not stretch it.
    let clock = Instant::now();
    let (mut child, port, stderr) = start_live_sim(&["--duration", "2", "--live-rate", "0.5"]);
    let socket = socket2::Socket::new(socket2::Domain::IPV4, socket2::Type::STREAM, None).unwrap();
    socket.set_recv_buffer_size(4096).unwrap();
    socket
        .connect(&SocketAddr::from(([127, 0, 0, 1], port)).into())
        .unwrap();
    let mut client = connect(socket.into(), port);
    let mut channels = BTreeMap::new();
    // Read until the first advertisement, subscribe to it all, then stall.
    loop {
        if let Message::Text(text) = client.read().unwrap() {
            let json: serde_json::Value = serde_json::from_str(&text).unwrap();
            if json["op"] == "advertise" {
                subscribe_all(&mut client, &json, &mut channels);
                break;
            }
        }
    }
    assert!(child.wait().unwrap().success());
    let wall = clock.elapsed().as_secs_f64();
    drop(client);
    let stderr = stderr.join().unwrap();
    assert!(stderr.contains("1 client(s) connected"), "{stderr}");
    let paced = streamed_span(&stderr) / 0.5;
    assert!(paced > 4.0, "the settling and the 2 s drive: {paced} s");
    assert!(
        wall > 0.9 * paced && wall < 1.05 * paced + 0.5,
        "wall {wall:.2} s against a paced {paced:.2} s"
    );
}

#[test]
fn bad_live_arguments_and_a_taken_port_are_errors_that_name_the_flag() {
    let taken = std::net::TcpListener::bind("127.0.0.1:0").unwrap();
    let addr = taken.local_addr().unwrap().to_string();
    let (code, _, stderr) = monodrive(&["sim", "--duration", "0.1", "--live", &addr]);
    assert_eq!(code, Some(1), "{stderr}");
    assert!(
        stderr.contains("--live")
            && stderr.contains(&addr)
            && stderr.contains("cannot serve there"),
        "{stderr}"
    );
    for (args, says) in [
        (
            vec!["--live", "no-such-host.invalid:1"],
            "expected HOST:PORT",
        ),
        (vec!["--live", "127.0.0.1"], "expected HOST:PORT"),
        (
            vec!["--live", "127.0.0.1:0", "--live-rate", "0"],
            "expected a finite rate > 0, or max",
        ),
        (
            vec!["--live", "127.0.0.1:0", "--live-rate", "inf"],
            "expected a finite rate > 0, or max",
        ),
        (vec!["--live-rate", "2"], "--live"),
    ] {
        let mut all = vec!["sim", "--duration", "0.1"];
        all.extend(&args);
        let (code, _, stderr) = monodrive(&all);
        assert_eq!(code, Some(2), "{args:?}: {stderr}");
        assert!(stderr.contains(says), "{args:?}: {stderr}");
    }
}

#[test]
fn clients_speaking_garbage_change_nothing_in_the_run() {
    let (mut child, port, stderr) = start_live_sim(&["--duration", "1", "--json"]);
    let addr = SocketAddr::from(([127, 0, 0, 1], port));
    // Not HTTP at all, then a WebSocket client sending nonsense and a bad subscription.
    let mut raw = TcpStream::connect(addr).unwrap();
    let _ = std::io::Write::write_all(&mut raw, b"\x00\xffnot a websocket handshake\r\n\r\n");
    let mut socket = connect(TcpStream::connect(addr).unwrap(), port);
    for junk in [
        Message::text("{not json"),
        Message::text(r#"{"op":"subscribe","subscriptions":[{"id":1,"channelId":999999}]}"#),
        Message::binary(vec![0xff; 64]),
    ] {
        socket.send(junk).unwrap();
    }
    assert!(child.wait().unwrap().success());
    let stderr = stderr.join().unwrap();
    assert!(
        stderr.contains("samples (t = "),
        "the run ended normally: {stderr}"
    );
}

#[test]
fn validate_live_streams_the_job_now_running_with_its_name_on_the_status_topic() {
    let out = std::env::temp_dir().join(format!("monodrive-live-out-{}", std::process::id()));
    let (mut child, port, stderr) = start_live(&[
        "validate",
        "--quiet",
        "--jobs",
        "1",
        "--scenarios",
        "tests/data/scenarios/good/small.toml",
        "--out",
        out.to_str().unwrap(),
        "--live-rate",
        "2",
    ]);
    let stream = TcpStream::connect(SocketAddr::from(([127, 0, 0, 1], port))).unwrap();
    let mut socket = connect(stream, port);
    let heard = listen(&mut socket);
    let status = child.wait().unwrap();
    let stderr = stderr.join().unwrap();
    assert!(status.success(), "{stderr}");
    let logs: Vec<_> = std::fs::read_dir(out.join("logs")).unwrap().collect();
    std::fs::remove_dir_all(&out).unwrap();
    assert!(!heard.jobs.is_empty(), "no status heard");
    assert_eq!(
        heard.jobs.len(),
        logs.len(),
        "one status per logged job: {:?}",
        heard.jobs
    );
    for topic in [
        "/multibody/scene",
        "/multibody/state",
        "/multibody/tf",
        "/paths",
        "/log",
    ] {
        assert!(
            heard.decoded.contains_key(topic),
            "{topic}: {:?}",
            heard.decoded.keys()
        );
    }
    // Streamed as it ran, paced at 2×: the job's whole 1.5 s of multibody,
    // at its 100 samples/s.
    let span = streamed_span(&stderr);
    assert!((span - 1.5).abs() < 0.02, "{span} s streamed: {stderr}");
    assert!(
        heard.decoded["/multibody/state"] > 50,
        "{:?}",
        heard.decoded
    );
}
