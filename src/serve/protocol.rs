//! The UM-Bridge protocol, version 1.0, as bifur serves it: the routes, their request
//! fields and reply bodies, and the error reply `{"error": {"type", "message"}}` with
//! the types of the reference server (`InvalidInput`, `ModelNotFound`,
//! `UnsupportedFeature`) and `ModelError` for a numerical failure, whose `kind` the
//! message begins with (and a `kind` field repeats).

use super::model::{CriticalSpeedsModel, Evaluation, ModelConfig};
use crate::api::ApiError;
use serde_json::{Value, json};

/// The protocol version served.
pub const PROTOCOL_VERSION: f64 = 1.0;

/// An error reply: the HTTP status, the protocol's error type, the message and, for a
/// model failure, its kind.
#[derive(Debug, Clone, PartialEq)]
pub struct ErrorReply {
    /// HTTP status (400 for a bad request, 404 for an unknown route, 500 for a failure
    /// of the model).
    pub status: u16,
    /// `InvalidInput`, `ModelNotFound`, `UnsupportedFeature` or `ModelError`.
    pub kind_of_error: &'static str,
    /// One line.
    pub message: String,
    /// The failure's kind ("no_hopf", "branch", ...), for `ModelError`.
    pub failure: Option<&'static str>,
}

impl ErrorReply {
    /// A bad request.
    pub fn invalid(message: impl Into<String>) -> Self {
        Self {
            status: 400,
            kind_of_error: "InvalidInput",
            message: message.into(),
            failure: None,
        }
    }

    /// The reply's body.
    pub fn body(&self) -> Value {
        let mut error = json!({"type": self.kind_of_error, "message": self.message});
        if let Some(kind) = self.failure {
            error["kind"] = json!(kind);
        }
        json!({ "error": error })
    }
}

impl From<ApiError> for ErrorReply {
    fn from(e: ApiError) -> Self {
        if e.is_input() {
            return ErrorReply::invalid(e.to_string());
        }
        ErrorReply {
            status: 500,
            kind_of_error: "ModelError",
            message: format!("{}: {e}", e.kind()),
            failure: Some(e.kind()),
        }
    }
}

/// A reply: a JSON body with its status.
pub type Reply = Result<Value, ErrorReply>;

/// The reply to `method path` with the request body `body` (already read; at most the
/// server's limit).
pub fn respond(model: &CriticalSpeedsModel, method: &str, path: &str, body: &[u8]) -> Reply {
    match (method, path) {
        ("GET", "/Info") => Ok(json!({
            "protocolVersion": PROTOCOL_VERSION,
            "models": [CriticalSpeedsModel::NAME],
        })),
        ("POST", route) if ROUTES.contains(&route) => {
            let request: Value = serde_json::from_slice(body)
                .map_err(|e| ErrorReply::invalid(format!("the request is not valid JSON: {e}")))?;
            let Some(object) = request.as_object() else {
                return Err(ErrorReply::invalid("the request must be a JSON object"));
            };
            check_name(object.get("name"))?;
            let config = model.config(object.get("config"))?;
            model_route(model, route, &request, &config)
        }
        (_, route) if route == "/Info" || ROUTES.contains(&route) => Err(ErrorReply {
            status: 405,
            kind_of_error: "InvalidInput",
            message: format!("{method} {route}: wrong method (GET /Info, POST the others)"),
            failure: None,
        }),
        _ => Err(ErrorReply {
            status: 404,
            kind_of_error: "UnsupportedFeature",
            message: format!(
                "{method} {path}: no such route (GET /Info; POST {})",
                ROUTES.join(", ")
            ),
            failure: None,
        }),
    }
}

/// The POST routes.
const ROUTES: [&str; 7] = [
    "/InputSizes",
    "/OutputSizes",
    "/ModelInfo",
    "/Evaluate",
    "/Gradient",
    "/ApplyJacobian",
    "/ApplyHessian",
];

fn check_name(name: Option<&Value>) -> Result<(), ErrorReply> {
    match name.and_then(Value::as_str) {
        Some(CriticalSpeedsModel::NAME) => Ok(()),
        Some(other) => Err(ErrorReply {
            status: 400,
            kind_of_error: "ModelNotFound",
            message: format!(
                "model '{other}' not found; this server has '{}'",
                CriticalSpeedsModel::NAME
            ),
            failure: None,
        }),
        None => Err(ErrorReply::invalid(
            "the request needs \"name\": the model's name (a string)",
        )),
    }
}

/// A model route's reply.
fn model_route(
    model: &CriticalSpeedsModel,
    route: &str,
    request: &Value,
    config: &ModelConfig,
) -> Reply {
    match route {
        "/InputSizes" => Ok(json!({"inputSizes": [model.input_size()]})),
        "/OutputSizes" => Ok(json!({"outputSizes": [2]})),
        "/ModelInfo" => Ok(json!({"support": {
            "Evaluate": true,
            "Gradient": true,
            "ApplyJacobian": true,
            "ApplyHessian": false,
        }})),
        "/Evaluate" => {
            let x = model.input(request.get("input"))?;
            let [v_l, v_nl] = model.evaluate(&x, config, Evaluation::Values)?.speeds;
            Ok(json!({"output": [[v_l, v_nl]]}))
        }
        "/Gradient" => {
            let x = model.input(request.get("input"))?;
            wrt_indices(request)?;
            let sens = vector(request.get("sens"), "sens", 2)?;
            let e = model.evaluate(&x, config, Evaluation::Gradient { sens: &sens })?;
            Ok(json!({"output": e.gradient_product}))
        }
        "/ApplyJacobian" => {
            let x = model.input(request.get("input"))?;
            wrt_indices(request)?;
            let v = vector(request.get("vec"), "vec", model.input_size())?;
            let e = model.evaluate(&x, config, Evaluation::Jacobian { vec: &v })?;
            Ok(json!({"output": e.jacobian_product}))
        }
        _ => Err(ErrorReply {
            status: 400,
            kind_of_error: "UnsupportedFeature",
            message: "ApplyHessian is not supported by critical_speeds (ModelInfo says so)".into(),
            failure: None,
        }),
    }
}

/// outWrt and inWrt: both 0 (one output vector, one input vector).
fn wrt_indices(request: &Value) -> Result<(), ErrorReply> {
    for (key, what) in [("outWrt", "output"), ("inWrt", "input")] {
        match request.get(key).and_then(Value::as_i64) {
            Some(0) => {}
            Some(i) => {
                return Err(ErrorReply::invalid(format!(
                    "{key} = {i}: {} has one {what} vector, index 0",
                    CriticalSpeedsModel::NAME
                )));
            }
            None => {
                return Err(ErrorReply::invalid(format!(
                    "the request needs \"{key}\": the index of the {what} vector (0)"
                )));
            }
        }
    }
    Ok(())
}

/// A JSON array of `len` finite numbers.
pub fn vector(value: Option<&Value>, what: &str, len: usize) -> Result<Vec<f64>, ErrorReply> {
    let items = value.and_then(Value::as_array).ok_or_else(|| {
        ErrorReply::invalid(format!("\"{what}\" must be an array of {len} numbers"))
    })?;
    if items.len() != len {
        return Err(ErrorReply::invalid(format!(
            "\"{what}\" has {} entries, expected {len}",
            items.len()
        )));
    }
    items
        .iter()
        .enumerate()
        .map(|(i, v)| match v.as_f64() {
            Some(x) if x.is_finite() => Ok(x),
            _ => Err(ErrorReply::invalid(format!(
                "{what}[{i}] = {v} is not a finite number"
            ))),
        })
        .collect()
}
