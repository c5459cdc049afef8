//! Every client → server message through the decoder the server runs on untrusted input.
//!
//! Run with (from shared-proto/rust)
//! ```text
//! cargo +nightly fuzz run client_msg fuzz/work/client_msg fuzz/corpus/client_msg -- -runs=1000000
//! ```
#![no_main]

use kappa_proto::ClientMsg;
use libfuzzer_sys::fuzz_target;

fuzz_target!(|data: &[u8]| {
    if let Ok(m) = ClientMsg::decode(data) {
        // Whatever decodes re-encodes canonically.
        assert_eq!(m.encode_vec().as_deref(), Ok(data));
    }
});
