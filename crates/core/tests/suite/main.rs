//! The core's integration tests, one binary (each file a module): built once, they link the
//! core once instead of ten times. `no_alloc` stays a binary of its own, since its counting
//! allocator is global.
#![cfg(test)]

mod comfort;
mod config;
mod controller;
mod grid;
mod lqr;
mod ratio;
mod safety;
mod scale_free;
mod schedule;
mod stops;
mod vector_sum;
mod watchdog;
