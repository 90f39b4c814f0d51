//! The core on a device: the host's side of a wire-protocol session (`fbm stream`), the
//! firmware under QEMU, and the memory budget a device needs.

pub mod budget;
pub mod loopback;
pub mod qemu;
pub mod session;
