//! `--live`: a WebSocket client on loopback (subprotocol `foxglove.sdk.v1`) subscribes to
//! `/particles` and a probe while the run goes on, and receives decodable messages.

use foxglove::messages::PointCloud;
use prost::Message as _;
use std::collections::HashMap;
use std::process::{Command, Stdio};
use std::time::{Duration, Instant};
use tungstenite::Message;
use tungstenite::client::IntoClientRequest;

mod common;

#[test]
fn a_websocket_client_receives_particles_and_probes() {
    let port = std::net::TcpListener::bind("127.0.0.1:0")
        .unwrap()
        .local_addr()
        .unwrap()
        .port();
    let addr = format!("127.0.0.1:{port}");
    let dir = common::temp_dir("live_view");
    let mut child = Command::new(common::binary())
        .args([
            "scenes/case1.ron",
            "--out",
            dir.join("live.mcap").to_str().unwrap(),
            "--live",
            &addr,
            "--duration",
            "30",
            "--set",
            "fluid.spacing=0.03",
            "--set",
            "scheme.time_step=4e-4",
            "--set",
            "output.rate=50.0",
            "--quiet",
        ])
        .current_dir(common::root())
        .stdout(Stdio::null())
        .stderr(Stdio::null())
        .spawn()
        .unwrap();

    let deadline = Instant::now() + Duration::from_secs(20);
    let mut socket = loop {
        let mut request = format!("ws://{addr}").into_client_request().unwrap();
        request
            .headers_mut()
            .insert("Sec-WebSocket-Protocol", "foxglove.sdk.v1".parse().unwrap());
        match tungstenite::connect(request) {
            Ok((socket, response)) => {
                let protocol = response.headers().get("Sec-WebSocket-Protocol").unwrap();
                assert_eq!(protocol, "foxglove.sdk.v1");
                break socket;
            }
            Err(_) if Instant::now() < deadline => std::thread::sleep(Duration::from_millis(100)),
            Err(e) => panic!("cannot connect to {addr}: {e}"),
        }
    };

    // Collect the advertised channels, then subscribe to /particles and the probe.
    let mut channels: HashMap<String, u64> = HashMap::new();
    while !(channels.contains_key("/particles") && channels.contains_key("/probes/left")) {
        assert!(
            Instant::now() < deadline,
            "channels not advertised: {channels:?}"
        );
        if let Message::Text(text) = socket.read().unwrap() {
            let v: serde_json::Value = serde_json::from_str(&text).unwrap();
            if v["op"] == "advertise" {
                for c in v["channels"].as_array().unwrap() {
                    channels.insert(
                        c["topic"].as_str().unwrap().into(),
                        c["id"].as_u64().unwrap(),
                    );
                }
            }
        }
    }
    let subscribe = serde_json::json!({
        "op": "subscribe",
        "subscriptions": [
            {"id": 1, "channelId": channels["/particles"]},
            {"id": 2, "channelId": channels["/probes/left"]},
        ]
    });
    socket
        .send(Message::Text(subscribe.to_string().into()))
        .unwrap();

    let (mut clouds, mut probes) = (0, 0);
    while clouds < 2 || probes < 2 {
        assert!(
            Instant::now() < deadline,
            "received {clouds} clouds, {probes} probes"
        );
        if let Message::Binary(data) = socket.read().unwrap() {
            // Message data: opcode 1, u32 subscription id, u64 log time, payload.
            if data[0] != 1 {
                continue;
            }
            let subscription = u32::from_le_bytes(data[1..5].try_into().unwrap());
            let payload = &data[13..];
            match subscription {
                1 => {
                    let cloud = PointCloud::decode(payload).unwrap();
                    assert_eq!(cloud.frame_id, "tank");
                    assert_eq!(cloud.data.len() / cloud.point_stride as usize, 580);
                    clouds += 1;
                }
                2 => {
                    let v: serde_json::Value = serde_json::from_slice(payload).unwrap();
                    assert!(v["elevation"].as_f64().unwrap().is_finite());
                    probes += 1;
                }
                other => panic!("unknown subscription {other}"),
            }
        }
    }
    let _ = Command::new("kill")
        .args(["-INT", &child.id().to_string()])
        .status();
    let status = child.wait().unwrap();
    assert_eq!(status.code(), Some(130));
}
