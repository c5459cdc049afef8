//! The WebTransport listener's TLS identity. QUIC always runs TLS 1.3, so even development needs
//! a certificate: the server makes a self-signed one (ECDSA P-256, valid [`SELF_SIGNED_DAYS`]
//! days from now, as browsers require of a certificate pinned by `serverCertificateHashes`) and
//! publishes its SHA-256 so that clients pin it; in production `--tls-cert`/`--tls-key` give a
//! certificate a browser trusts, and nothing is pinned.

use std::path::Path;

use wtransport::Identity;

/// Days a self-signed certificate is valid (browsers refuse pins of certificates valid for more
/// than 14 days).
pub const SELF_SIGNED_DAYS: u32 = 13;

/// The identity and, for a self-signed one, the hash clients pin.
pub struct WtIdentity {
    /// Certificate chain and key.
    pub identity: Identity,
    /// SHA-256 of the certificate (DER), lowercase hex: set for a self-signed certificate.
    pub pinned_hash: Option<String>,
}

/// Lowercase hex of `bytes`.
#[must_use]
pub fn hex(bytes: &[u8]) -> String {
    use std::fmt::Write as _;
    bytes.iter().fold(String::new(), |mut s, b| {
        let _ = write!(s, "{b:02x}");
        s
    })
}

/// A fresh self-signed identity for `localhost`, `127.0.0.1`, `::1` and `extra_names` (the host
/// names or addresses clients use).
///
/// # Errors
/// A name that is not a valid subject alternative name.
pub fn self_signed(extra_names: &[String]) -> anyhow::Result<WtIdentity> {
    let mut names: Vec<String> = vec!["localhost".into(), "127.0.0.1".into(), "::1".into()];
    names.extend(extra_names.iter().cloned());
    let identity = Identity::self_signed_builder()
        .subject_alt_names(&names)
        .from_now_utc()
        .validity_days(SELF_SIGNED_DAYS)
        .build()
        .map_err(|e| anyhow::anyhow!("self-signed certificate: {e}"))?;
    let hash = identity
        .certificate_chain()
        .as_slice()
        .first()
        .map(|c| hex(c.hash().as_ref()));
    Ok(WtIdentity {
        identity,
        pinned_hash: hash,
    })
}

/// The identity in PEM files `cert` (the chain) and `key` (PKCS#8, SEC1 or RSA key).
///
/// # Errors
/// A file that cannot be read or parsed.
pub async fn from_files(cert: &Path, key: &Path) -> anyhow::Result<WtIdentity> {
    let identity = Identity::load_pemfiles(cert, key).await.map_err(|e| {
        anyhow::anyhow!(
            "TLS certificate {} / key {}: {e}",
            cert.display(),
            key.display()
        )
    })?;
    Ok(WtIdentity {
        identity,
        pinned_hash: None,
    })
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn a_self_signed_certificate_is_pinnable() {
        let id = self_signed(&[]).expect("builds");
        let hash = id.pinned_hash.expect("a hash");
        assert_eq!(hash.len(), 64);
        assert!(
            hash.bytes()
                .all(|b| b.is_ascii_hexdigit() && !b.is_ascii_uppercase())
        );
        assert_eq!(hex(&[0x0a, 0xff]), "0aff");
    }
}
