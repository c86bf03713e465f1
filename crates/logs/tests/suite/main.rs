//! The log crate's integration tests, one binary (each file a module): built once, they link
//! the crate once.
#![cfg(test)]

mod borealtc;
mod irregular;
mod malformed;
mod mcap_hostile;
mod mcap_out;
mod vector_sum;
