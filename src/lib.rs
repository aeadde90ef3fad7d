//! # bifur
//!
//! Critical speeds of the Cooperrider bogie (Bigoni, Engsig-Karup and True 2012) by
//! numerical continuation, built on the railway-agnostic `continuation` crate.
//!
//! - [`model`]: the bogie (parameters, creep and flange laws, vector field);
//! - [`critical`]: the critical speeds v_L (Hopf point of the trivial solution) and v_NL
//!   (the lowest stable orbit of the hunting branch), cold or warm from a neighbour's folds;
//! - [`curve`]: v_L and v_NL as curves in a second parameter;
//! - [`simulate`]: time series at constant speed;
//! - [`plot`]: SVG figures;
//! - [`api`]: entry points for programs that embed bifur (the Python package, the model
//!   server): parameters by name, results as the command's JSON or as numbers;
//! - [`serve`]: the UM-Bridge model server (`bifur serve`);
//! - [`cli`]: the command-line interface (one file per subcommand).

pub mod api;
pub mod cli;
pub mod critical;
pub mod curve;
pub mod diagram;
pub mod model;
pub mod plot;
pub mod ramp;
pub mod serve;
pub mod simulate;
pub mod studies;
