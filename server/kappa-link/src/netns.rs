//! Network namespaces through `ip netns` (iproute2): [`Netns`] creates one and deletes it when
//! dropped (or only names one it was given), runs `ip` inside it, builds a command that runs
//! inside it ([`Netns::command`]), and runs a closure on a thread that has entered it
//! ([`Netns::run_in`], setns(2)) so that sockets made there live in the namespace.
//!
//! Names made here are `kappa-link-{pid}-{n}-{side}`; [`remove_stale`] deletes the ones whose
//! process is gone (a run killed with SIGKILL cannot clean up after itself).

use std::fs::File;
use std::io;
use std::process::{Command, Stdio};

/// The prefix of every namespace this crate creates.
pub const PREFIX: &str = "kappa-link-";

/// A network namespace, deleted on drop if this value created it.
#[derive(Debug)]
pub struct Netns {
    name: String,
    owned: bool,
}

/// Run `ip ARGS`, turning a failure into an error carrying its stderr.
pub(crate) fn ip(args: &[&str]) -> io::Result<()> {
    let out = Command::new("ip")
        .args(args)
        .stdin(Stdio::null())
        .output()?;
    if out.status.success() {
        Ok(())
    } else {
        Err(io::Error::other(format!(
            "ip {}: {}",
            args.join(" "),
            String::from_utf8_lossy(&out.stderr).trim()
        )))
    }
}

impl Netns {
    /// Create the namespace `name` (an error if it exists) with its loopback up.
    ///
    /// # Errors
    /// `ip netns add` failed (not root, the name is taken).
    pub fn create(name: &str) -> io::Result<Self> {
        ip(&["netns", "add", name])?;
        let ns = Self {
            name: name.to_owned(),
            owned: true,
        };
        ns.ip(&["link", "set", "lo", "up"])?;
        Ok(ns)
    }

    /// An existing namespace, left in place on drop.
    #[must_use]
    pub fn existing(name: &str) -> Self {
        Self {
            name: name.to_owned(),
            owned: false,
        }
    }

    /// Its name.
    #[must_use]
    pub fn name(&self) -> &str {
        &self.name
    }

    /// Run `ip ARGS` inside it (`ip -n NAME ARGS`).
    ///
    /// # Errors
    /// The command failed; the error carries its stderr.
    pub fn ip(&self, args: &[&str]) -> io::Result<()> {
        let mut all = vec!["-n", self.name.as_str()];
        all.extend_from_slice(args);
        ip(&all)
    }

    /// A command that runs `program` inside the namespace (`ip netns exec NAME program`).
    #[must_use]
    pub fn command(&self, program: impl AsRef<std::ffi::OsStr>) -> Command {
        let mut c = Command::new("ip");
        c.args(["netns", "exec", self.name.as_str()]).arg(program);
        c
    }

    /// Run `f` on a new thread that has entered the namespace and return its result: sockets
    /// it creates belong to the namespace and may then be used from any thread.
    ///
    /// # Errors
    /// The namespace file could not be opened or entered.
    pub fn run_in<T: Send + 'static>(
        &self,
        f: impl FnOnce() -> T + Send + 'static,
    ) -> io::Result<T> {
        let file = File::open(format!("/run/netns/{}", self.name))?;
        std::thread::spawn(move || {
            rustix::thread::move_into_link_name_space(
                std::os::fd::AsFd::as_fd(&file),
                Some(rustix::thread::LinkNameSpaceType::Network),
            )?;
            Ok(f())
        })
        .join()
        .map_err(|_| io::Error::other("the thread in the namespace panicked"))?
    }
}

impl Drop for Netns {
    fn drop(&mut self) {
        if self.owned {
            // Nothing more can be done about a failure here than to say so.
            if let Err(e) = ip(&["netns", "del", &self.name]) {
                eprintln!("kappa-link: {e}");
            }
        }
    }
}

/// Delete the namespaces named `kappa-link-{pid}-…` whose process no longer exists; returns
/// their names.
#[must_use]
pub fn remove_stale() -> Vec<String> {
    let Ok(dir) = std::fs::read_dir("/run/netns") else {
        return Vec::new();
    };
    let mut removed = Vec::new();
    for entry in dir.flatten() {
        let name = entry.file_name().to_string_lossy().into_owned();
        let Some(pid) = name
            .strip_prefix(PREFIX)
            .and_then(|rest| rest.split('-').next())
            .and_then(|p| p.parse::<u32>().ok())
        else {
            continue;
        };
        if std::path::Path::new(&format!("/proc/{pid}")).exists() {
            continue;
        }
        if ip(&["netns", "del", &name]).is_ok() {
            removed.push(name);
        }
    }
    removed
}
