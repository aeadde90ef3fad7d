//! `bifur serve`'s model server in process, through raw HTTP: the protocol's replies,
//! the numbers of `bifur critical` (values bit for bit, gradients against the
//! sensitivities of all parameters), every kind of bad request answered with the
//! protocol's error and the server still serving, and a clean stop.

use bifur::api::critical::{CriticalRequest, critical_record};
use bifur::model::BogieParams;
use bifur::serve::{CriticalSpeedsModel, Server};
use serde_json::{Value, json};
use std::io::{Read, Write};
use std::net::{SocketAddr, TcpStream};

/// One HTTP request; the status and the JSON body of the reply.
fn http(addr: SocketAddr, method: &str, path: &str, body: &str) -> (u16, Value) {
    let mut s = TcpStream::connect(addr).unwrap();
    write!(
        s,
        "{method} {path} HTTP/1.1\r\nHost: test\r\nContent-Type: application/json\r\nContent-Length: {}\r\nConnection: close\r\n\r\n{body}",
        body.len()
    )
    .unwrap();
    let mut reply = String::new();
    s.read_to_string(&mut reply).unwrap();
    let status: u16 = reply[9..12].parse().unwrap();
    let json = reply.split_once("\r\n\r\n").unwrap().1;
    (status, serde_json::from_str(json).unwrap())
}

fn post(addr: SocketAddr, path: &str, body: Value) -> (u16, Value) {
    http(addr, "POST", path, &body.to_string())
}

const PRINTED: [f64; 3] = [2.71e6, 182_300.0, 29_200.0];

fn start() -> (
    SocketAddr,
    bifur::serve::Stopper,
    std::thread::JoinHandle<u64>,
) {
    let names: Vec<String> = ["k6", "k4", "D2"].iter().map(|s| s.to_string()).collect();
    let model = CriticalSpeedsModel::new(&names, BogieParams::default()).unwrap();
    let server = Server::bind("127.0.0.1:0", model, 2).unwrap();
    let addr = server.local_addr().unwrap();
    let stop = server.stopper();
    (addr, stop, std::thread::spawn(move || server.run()))
}

#[test]
fn serves_the_protocol_with_the_commands_numbers() {
    let (addr, stop, handle) = start();
    let (status, info) = http(addr, "GET", "/Info", "");
    assert_eq!(status, 200);
    assert_eq!(
        info,
        json!({"protocolVersion": 1.0, "models": ["critical_speeds"]})
    );
    let name = json!({"name": "critical_speeds", "config": {}});
    assert_eq!(
        post(addr, "/InputSizes", name.clone()).1,
        json!({"inputSizes": [3]})
    );
    assert_eq!(
        post(addr, "/OutputSizes", name.clone()).1,
        json!({"outputSizes": [2]})
    );
    let support = post(addr, "/ModelInfo", name).1;
    assert_eq!(support["support"]["Gradient"], json!(true));
    assert_eq!(support["support"]["ApplyHessian"], json!(false));

    // Evaluate: `bifur critical`'s numbers, bit for bit.
    let record = critical_record(&BogieParams::default(), &CriticalRequest::default()).unwrap();
    let (status, out) = post(
        addr,
        "/Evaluate",
        json!({"name": "critical_speeds", "input": [PRINTED]}),
    );
    assert_eq!(status, 200);
    assert_eq!(
        out["output"],
        json!([[record["v_linear"], record["v_nonlinear"]]])
    );

    // config.set moves the other parameters: m doubled is `--set m=9926`.
    let mut heavy = BogieParams::default();
    heavy.set("m", 9926.0).unwrap();
    let heavy_record = critical_record(&heavy, &CriticalRequest::default()).unwrap();
    let out = post(
        addr,
        "/Evaluate",
        json!({"name": "critical_speeds", "input": [PRINTED], "config": {"set": {"m": 9926}}}),
    )
    .1;
    assert_eq!(out["output"][0][1], heavy_record["v_nonlinear"]);

    // Gradient and ApplyJacobian: the sensitivities of `critical --gradient` (all
    // parameters at once there, the three inputs here: the same to 1e-8 relative).
    let full = critical_record(
        &BogieParams::default(),
        &CriticalRequest {
            gradient: true,
            ..CriticalRequest::default()
        },
    )
    .unwrap();
    let g = |which: &str, name: &str| full["gradient"][which][name].as_f64().unwrap();
    let sens = [0.3, -1.7];
    let (status, out) = post(
        addr,
        "/Gradient",
        json!({"name": "critical_speeds", "outWrt": 0, "inWrt": 0, "input": [PRINTED], "sens": sens}),
    );
    assert_eq!(status, 200, "{out}");
    for (k, name) in ["k6", "k4", "D2"].iter().enumerate() {
        let expected = sens[0] * g("v_linear", name) + sens[1] * g("v_nonlinear", name);
        let got = out["output"][k].as_f64().unwrap();
        assert!(
            (got - expected).abs() <= 1e-8 * expected.abs(),
            "{name}: {got} vs {expected}"
        );
    }
    let vec = [1.0, 0.0, 0.0];
    let out = post(
        addr,
        "/ApplyJacobian",
        json!({"name": "critical_speeds", "outWrt": 0, "inWrt": 0, "input": [PRINTED], "vec": vec}),
    )
    .1;
    let jv: Vec<f64> = serde_json::from_value(out["output"].clone()).unwrap();
    assert!((jv[0] - g("v_linear", "k6")).abs() <= 1e-8 * jv[0].abs());
    assert!((jv[1] - g("v_nonlinear", "k6")).abs() <= 1e-8 * jv[1].abs());

    stop.stop();
    assert_eq!(handle.join().unwrap(), 8, "requests answered");
}

#[test]
fn every_bad_request_gets_the_protocols_error_and_the_server_goes_on() {
    let (addr, stop, handle) = start();
    let ok = json!({"name": "critical_speeds", "input": [PRINTED]});
    let cases: Vec<(&str, String, u16, &str, &str)> = vec![
        ("/Evaluate", "{not json".into(), 400, "InvalidInput", "not valid JSON"),
        ("/Evaluate", "[1, 2]".into(), 400, "InvalidInput", "JSON object"),
        (
            "/Evaluate",
            json!({"input": [PRINTED]}).to_string(),
            400,
            "InvalidInput",
            "needs \"name\"",
        ),
        (
            "/Evaluate",
            json!({"name": "other", "input": [PRINTED]}).to_string(),
            400,
            "ModelNotFound",
            "model 'other' not found",
        ),
        (
            "/Evaluate",
            json!({"name": "critical_speeds", "input": [[1.0, 2.0]]}).to_string(),
            400,
            "InvalidInput",
            "has 2 entries, expected 3",
        ),
        (
            "/Evaluate",
            json!({"name": "critical_speeds", "input": [PRINTED, PRINTED]}).to_string(),
            400,
            "InvalidInput",
            "has 2 vectors",
        ),
        (
            "/Evaluate",
            json!({"name": "critical_speeds", "input": [[2.71e6, "x", 29200]]}).to_string(),
            400,
            "InvalidInput",
            "input[0][1] = \"x\" is not a finite number",
        ),
        (
            "/Evaluate",
            r#"{"name": "critical_speeds", "input": [[2.71e6, 1e999, 29200]]}"#.into(),
            400,
            "InvalidInput",
            "not valid JSON",
        ),
        (
            "/Evaluate",
            json!({"name": "critical_speeds", "input": [[-1.0, 182300, 29200]]}).to_string(),
            400,
            "InvalidInput",
            "parameter k6 = -1 is invalid",
        ),
        (
            "/Evaluate",
            json!({"name": "critical_speeds", "input": [PRINTED], "config": {"tolerance": 1}})
                .to_string(),
            400,
            "InvalidInput",
            "config key 'tolerance' is not known",
        ),
        (
            "/Evaluate",
            json!({"name": "critical_speeds", "input": [PRINTED], "config": {"set": {"k6": 1e6}}})
                .to_string(),
            400,
            "InvalidInput",
            "which is an input of the model",
        ),
        (
            "/Evaluate",
            json!({"name": "critical_speeds", "input": [PRINTED], "config": {"set": {"zz": 1}}})
                .to_string(),
            400,
            "InvalidInput",
            "unknown parameter 'zz'",
        ),
        (
            "/Evaluate",
            json!({"name": "critical_speeds", "input": [PRINTED], "config": {"segments": 0}})
                .to_string(),
            400,
            "InvalidInput",
            "config.segments = 0",
        ),
        (
            "/Gradient",
            json!({"name": "critical_speeds", "outWrt": 1, "inWrt": 0, "input": [PRINTED], "sens": [1, 0]})
                .to_string(),
            400,
            "InvalidInput",
            "outWrt = 1",
        ),
        (
            "/Gradient",
            json!({"name": "critical_speeds", "outWrt": 0, "inWrt": 0, "input": [PRINTED], "sens": [1]})
                .to_string(),
            400,
            "InvalidInput",
            "\"sens\" has 1 entries, expected 2",
        ),
        (
            "/ApplyHessian",
            ok.to_string(),
            400,
            "UnsupportedFeature",
            "ApplyHessian is not supported",
        ),
        ("/Nothing", ok.to_string(), 404, "UnsupportedFeature", "no such route"),
        (
            "/Evaluate",
            json!({"name": "critical_speeds", "input": [PRINTED], "config": {"set": {"lambda": 0.001}}})
                .to_string(),
            500,
            "ModelError",
            "no_hopf: no linear critical speed",
        ),
    ];
    for (path, body, status, kind, message) in cases {
        let (s, reply) = http(addr, "POST", path, &body);
        assert_eq!(s, status, "{path} {body}: {reply}");
        assert_eq!(
            reply["error"]["type"],
            json!(kind),
            "{path} {body}: {reply}"
        );
        let m = reply["error"]["message"].as_str().unwrap();
        assert!(m.contains(message), "{path} {body}: {m}");
        assert!(!m.contains('\n'));
    }
    let failure = post(
        addr,
        "/Evaluate",
        json!({"name": "critical_speeds", "input": [PRINTED], "config": {"set": {"lambda": 0.001}}}),
    )
    .1;
    assert_eq!(failure["error"]["kind"], json!("no_hopf"));
    // Still serving, with the same numbers.
    let (s, out) = post(addr, "/Evaluate", ok);
    assert_eq!(s, 200);
    assert!(out["output"][0][1].as_f64().unwrap() > 60.0);
    let (s, _) = http(addr, "GET", "/Evaluate", "");
    assert_eq!(s, 405);
    stop.stop();
    handle.join().unwrap();
}

#[test]
fn the_model_refuses_bad_inputs_at_the_start() {
    let model = |names: &[&str]| {
        let names: Vec<String> = names.iter().map(|s| s.to_string()).collect();
        CriticalSpeedsModel::new(&names, BogieParams::default())
            .err()
            .map(|e| e.to_string())
    };
    assert!(model(&[]).unwrap().contains("no parameter"));
    assert!(
        model(&["k6", "q"])
            .unwrap()
            .contains("unknown parameter 'q'")
    );
    assert!(model(&["kappa"]).unwrap().contains("derived"));
    assert!(model(&["k6", "k6"]).unwrap().contains("twice"));
    assert!(model(&["m", "lambda"]).is_none());
}
