//! The node's integration tests, one binary (each file a module): built once, they link the
//! node once instead of seven times. `common` is the bench they share.
#![cfg(test)]

mod common;

mod adapter_decisions;
mod hostile;
mod limit;
mod live;
mod parameters_dds;
mod rhythm;
mod task;
mod timing;
