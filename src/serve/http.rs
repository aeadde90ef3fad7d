//! The HTTP side of `bifur serve`, on tiny_http: a blocking server whose `recv` several
//! threads share, so `--threads` workers each take the next request and run it to its
//! reply; requests beyond that wait in the listen queue. The model's work is CPU-bound
//! and synchronous, so an async runtime (hyper, axum) would add a dependency tree ten
//! times the size and buy nothing here; tiny_http is small, has no unsafe code of its
//! own to audit beyond the standard library's sockets, and is used widely (e.g. by
//! `rouille` and by Prometheus exporters).
//!
//! A stop ([`Stopper::stop`], from a signal handler) lets each worker finish the request
//! it holds, then return; [`Server::run`] returns when all have.

use super::model::CriticalSpeedsModel;
use super::protocol::{ErrorReply, respond};
use std::io::Read;
use std::net::SocketAddr;
use std::sync::Arc;
use std::sync::atomic::{AtomicBool, AtomicU64, Ordering};
use std::time::Duration;

/// The largest request body read [bytes]; a larger one is refused.
pub const MAX_BODY: usize = 1 << 20;

/// How often an idle worker looks at the stop flag.
const POLL: Duration = Duration::from_millis(100);

/// A bound server, not yet serving.
pub struct Server {
    http: Arc<tiny_http::Server>,
    model: Arc<CriticalSpeedsModel>,
    threads: usize,
    stop: Arc<AtomicBool>,
    served: Arc<AtomicU64>,
}

/// Stops a running [`Server`] (clone it into a signal handler).
#[derive(Debug, Clone)]
pub struct Stopper(Arc<AtomicBool>);

impl Stopper {
    /// Asks the workers to stop after their current request.
    pub fn stop(&self) {
        self.0.store(true, Ordering::SeqCst);
    }
}

impl Server {
    /// Binds `addr` ("127.0.0.1:4242"; port 0 picks a free one) for `model` with
    /// `threads` workers (at least 1).
    pub fn bind(addr: &str, model: CriticalSpeedsModel, threads: usize) -> Result<Self, String> {
        let http =
            tiny_http::Server::http(addr).map_err(|e| format!("cannot listen on {addr}: {e}"))?;
        Ok(Self {
            http: Arc::new(http),
            model: Arc::new(model),
            threads: threads.max(1),
            stop: Arc::new(AtomicBool::new(false)),
            served: Arc::new(AtomicU64::new(0)),
        })
    }

    /// The address the server listens on.
    pub fn local_addr(&self) -> Option<SocketAddr> {
        self.http.server_addr().to_ip()
    }

    /// A handle that stops the server.
    pub fn stopper(&self) -> Stopper {
        Stopper(self.stop.clone())
    }

    /// Serves until stopped; returns the number of requests answered.
    pub fn run(self) -> u64 {
        std::thread::scope(|scope| {
            for _ in 0..self.threads {
                scope.spawn(|| self.worker());
            }
        });
        self.served.load(Ordering::SeqCst)
    }

    fn worker(&self) {
        while !self.stop.load(Ordering::SeqCst) {
            match self.http.recv_timeout(POLL) {
                Ok(Some(request)) => {
                    self.answer(request);
                    self.served.fetch_add(1, Ordering::SeqCst);
                }
                Ok(None) => {}
                Err(e) => eprintln!("bifur serve: accepting a request failed: {e}"),
            }
        }
    }

    /// Reads, answers and logs one request (errors on one line of stderr).
    fn answer(&self, mut request: tiny_http::Request) {
        let method = request.method().as_str().to_string();
        let path = request.url().split('?').next().unwrap_or("").to_string();
        let mut body = Vec::new();
        let read = request
            .as_reader()
            .take(MAX_BODY as u64 + 1)
            .read_to_end(&mut body);
        let reply = match read {
            Err(e) => Err(ErrorReply::invalid(format!("cannot read the request: {e}"))),
            Ok(_) if body.len() > MAX_BODY => Err(ErrorReply::invalid(format!(
                "the request is larger than {MAX_BODY} bytes"
            ))),
            Ok(_) => respond(&self.model, &method, &path, &body),
        };
        let (status, json) = match reply {
            Ok(v) => (200, v),
            Err(e) => {
                eprintln!(
                    "bifur serve: {method} {path}: {} {}",
                    e.kind_of_error, e.message
                );
                (e.status, e.body())
            }
        };
        let header = tiny_http::Header::from_bytes(&b"Content-Type"[..], &b"application/json"[..])
            .expect("a valid header");
        let response = tiny_http::Response::from_string(json.to_string())
            .with_status_code(status)
            .with_header(header);
        if let Err(e) = request.respond(response) {
            eprintln!("bifur serve: {method} {path}: the reply could not be sent: {e}");
        }
    }
}
