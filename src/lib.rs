//! Root package: hosts the integration tests and benchmarks.
