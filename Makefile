# The two commands of the README. Nothing beyond a Rust toolchain and Python 3 is assumed.
.PHONY: test test-rust

test: test-rust

test-rust:
	cargo test --locked
