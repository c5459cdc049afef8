//! Random bytes from the operating system: match ids, join codes, rejoin tokens and seeds.

/// Random bytes from the OS.
///
/// # Panics
/// If the OS has no entropy source — the server cannot issue tokens safely without one.
pub fn random_bytes<const N: usize>() -> [u8; N] {
    let mut b = [0u8; N];
    getrandom::fill(&mut b).expect("the OS random number generator is available");
    b
}
