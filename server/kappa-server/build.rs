//! Build script. Does nothing unless the `agones` feature is on; then it compiles the Agones SDK
//! protos vendored in `tests/agones/proto` (copies of those the `agones` crate ships) into the
//! *server* side of the SDK, which the stand-in sidecar of `tests/agones/` serves. The `agones`
//! crate compiles the same files into the client the server uses, so both ends speak one schema.

fn main() {
    println!("cargo:rerun-if-changed=build.rs");
    #[cfg(feature = "agones")]
    stand_in_sdk_server();
}

#[cfg(feature = "agones")]
fn stand_in_sdk_server() {
    println!("cargo:rerun-if-changed=tests/agones/proto");
    tonic_build::configure()
        .build_client(false)
        .build_server(true)
        .compile_protos(&["tests/agones/proto/sdk.proto"], &["tests/agones/proto"])
        .expect("compile the Agones SDK protos (feature `agones` needs protoc: apt-get install protobuf-compiler)");
}
