//! The generated C header (codegen's `c_header`), compiled at `-O2` with the C compiler
//! the `cc` crate finds, as a shared library, and called through FFI.
//!
//! The root package has no build script (it would run on every `cargo test`); the benches
//! and the allocation test generate and compile the C they need when they start, into
//! `CARGO_TARGET_TMPDIR` (or `$HMD_BENCH_C_DIR`, see [`dir`]), reusing a library whose
//! source has not changed.

use super::fixtures::{self, ChainId};
use hmd_codegen::abi::Signature;
use hmd_codegen::{Axes, KernelSpec};
use std::ffi::{c_char, c_int, c_void, CStr, CString};
use std::path::{Path, PathBuf};

/// `void P_ik(const double *target, double *joints, uint32_t *status)`.
pub type IkFn = unsafe extern "C" fn(*const f64, *mut f64, *mut u32);
/// `void P_fk(const double *joints, double *target)`.
pub type FkFn = unsafe extern "C" fn(*const f64, *mut f64);
/// `void P_ik_many(size_t n, const double *targets, double *joints, uint32_t *status)`.
pub type IkManyFn = unsafe extern "C" fn(usize, *const f64, *mut f64, *mut u32);

#[link(name = "dl")]
extern "C" {
    fn dlopen(filename: *const c_char, flag: c_int) -> *mut c_void;
    fn dlsym(handle: *mut c_void, symbol: *const c_char) -> *mut c_void;
    fn dlerror() -> *mut c_char;
}
const RTLD_NOW: c_int = 2;

/// One compiled chain/order: the `ik` and `fk` kernels.
#[derive(Clone, Copy)]
pub struct CKernel {
    /// Chain.
    pub chain: ChainId,
    /// Order n.
    pub order: usize,
    /// The inverse.
    pub ik: IkFn,
    /// The forward kinematics.
    pub fk: FkFn,
    /// The batch inverse.
    pub ik_many: IkManyFn,
    /// The library's `P_LANES_WIDTH` (0: chosen by the CPU; 8, 4, 2 forced), an `int` the
    /// benchmark sets to time each lane width.
    lanes_width: *mut c_int,
    /// Buffer lengths from the ABI (target, ik joints, fk joints), computed when loaded so
    /// that a call allocates nothing.
    lens: [usize; 3],
}

impl CKernel {
    /// Forces the batch's lane width (8 needs AVX-512, 4 AVX2 and FMA; 0: the CPU's).
    pub fn set_lanes_width(&self, width: c_int) {
        assert!(matches!(width, 0 | 2 | 4 | 8), "lane width {width}");
        // SAFETY: a plain `int` of the loaded library, read by its batch entry points,
        // written here while no batch call runs (the benchmarks are single-threaded).
        unsafe { *self.lanes_width = width }
    }

    /// Safe call of the inverse on flat buffers of the right length.
    pub fn ik(&self, target: &[f64], joints: &mut [f64], status: &mut [u32; 2]) {
        assert_eq!(target.len(), self.lens[0], "target length");
        assert_eq!(joints.len(), self.lens[1], "joints length");
        // SAFETY: the generated function reads and writes the buffers of its ABI signature;
        // the lengths are checked above and the buffers do not alias.
        unsafe { (self.ik)(target.as_ptr(), joints.as_mut_ptr(), status.as_mut_ptr()) }
    }

    /// Safe call of the batch inverse on `n` items back to back.
    pub fn ik_many(&self, targets: &[f64], joints: &mut [f64], status: &mut [u32]) {
        let n = status.len() / 2;
        assert_eq!(status.len(), 2 * n, "status length");
        assert_eq!(targets.len(), n * self.lens[0], "targets length");
        assert_eq!(joints.len(), n * self.lens[1], "joints length");
        // SAFETY: n items of the ABI's buffer lengths each, checked above; no aliasing.
        unsafe {
            (self.ik_many)(
                n,
                targets.as_ptr(),
                joints.as_mut_ptr(),
                status.as_mut_ptr(),
            )
        }
    }

    /// Safe call of the forward kinematics.
    pub fn fk(&self, joints: &[f64], target: &mut [f64]) {
        assert_eq!(joints.len(), self.lens[2], "joints length");
        assert_eq!(target.len(), self.lens[0], "target length");
        // SAFETY: buffers of the ABI signature; lengths checked, no aliasing.
        unsafe { (self.fk)(joints.as_ptr(), target.as_mut_ptr()) }
    }
}

/// The length of buffer `name` of a kernel signature.
fn len(sig: &Signature, name: &str) -> usize {
    sig.param(name).expect("a parameter of the ABI").len()
}

/// The code generator's spec of a chain at an order (constant axes).
pub fn spec(chain: ChainId, order: usize) -> KernelSpec {
    let lines = fixtures::chain(chain).lines().to_owned();
    KernelSpec {
        name: chain.name().to_string(),
        order,
        axes: Axes::Constant(lines),
        scalar: hmd_codegen::ScalarType::F64,
    }
}

fn target_triple() -> &'static str {
    if cfg!(all(target_arch = "x86_64", target_os = "linux")) {
        "x86_64-unknown-linux-gnu"
    } else if cfg!(all(target_arch = "aarch64", target_os = "linux")) {
        "aarch64-unknown-linux-gnu"
    } else if cfg!(all(target_arch = "aarch64", target_os = "macos")) {
        "aarch64-apple-darwin"
    } else {
        "x86_64-apple-darwin"
    }
}

/// The compiler command: the `cc` crate's choice for this target at `-O2`, position
/// independent. Returned as text too, for the report.
pub fn compiler() -> std::process::Command {
    let triple = target_triple();
    cc::Build::new()
        .opt_level(2)
        .debug(false)
        .target(triple)
        .host(triple)
        .pic(true)
        .cargo_metadata(false)
        .warnings(false)
        .get_compiler()
        .to_command()
}

fn hash(s: &str) -> u64 {
    use std::hash::{Hash, Hasher};
    let mut h = std::collections::hash_map::DefaultHasher::new();
    s.hash(&mut h);
    h.finish()
}

/// The C symbol prefix of a chain and order.
fn prefix(chain: ChainId, order: usize) -> String {
    format!("{}_o{order}", chain.name())
}

/// The C source of one kernel pair: the header in implementation mode (the functions have
/// external linkage), after `defines` (`{UP}` stands for the prefix in capitals).
fn source(chain: ChainId, order: usize, defines: &str) -> String {
    let prefix = prefix(chain, order);
    let defines = defines.replace("{UP}", &prefix.to_ascii_uppercase());
    let header = hmd_codegen::c_header(&spec(chain, order), &prefix).expect("C header generates");
    // P_LANES_WIDTH is read in an expression, so a variable makes it settable at run time.
    let up = prefix.to_ascii_uppercase();
    format!(
        "{defines}\nint {prefix}_lanes_width = 0;\n#define {up}_LANES_WIDTH {prefix}_lanes_width\n\
         #define {up}_IMPLEMENTATION\n{header}"
    )
}

fn compile(c_file: &Path, so: &Path) {
    let mut cmd = compiler();
    cmd.arg("-shared").arg("-o").arg(so).arg(c_file);
    let out = cmd.output().expect("C compiler runs");
    assert!(
        out.status.success(),
        "C compilation failed: {cmd:?}\n{}",
        String::from_utf8_lossy(&out.stderr)
    );
}

fn load(so: &Path, chain: ChainId, order: usize) -> CKernel {
    let path = CString::new(so.to_str().expect("utf-8 path")).unwrap();
    // SAFETY: dlopen/dlsym with valid C strings; the library stays loaded for the process
    // (never dlclose'd), so the function pointers stay valid; their signatures are those
    // of the header's `P_ik` and `P_fk` (constant axes).
    unsafe {
        let h = dlopen(path.as_ptr(), RTLD_NOW);
        if h.is_null() {
            panic!("dlopen {}: {:?}", so.display(), CStr::from_ptr(dlerror()));
        }
        let sym = |name: &CStr| {
            let p = dlsym(h, name.as_ptr());
            assert!(!p.is_null(), "dlsym {name:?} in {}", so.display());
            p
        };
        let name = |kind: &str| CString::new(format!("{}_{kind}", prefix(chain, order))).unwrap();
        let ik = sym(&name("ik"));
        let fk = sym(&name("fk"));
        let ik_many = sym(&name("ik_many"));
        let lanes_width = sym(&name("lanes_width")).cast::<c_int>();
        let (ik_sig, fk_sig) = (
            Signature::ik(order + 1, false),
            Signature::fk(order + 1, false),
        );
        CKernel {
            chain,
            order,
            lens: [
                len(&ik_sig, "target"),
                len(&ik_sig, "joints"),
                len(&fk_sig, "joints"),
            ],
            ik: std::mem::transmute::<*mut c_void, IkFn>(ik),
            fk: std::mem::transmute::<*mut c_void, FkFn>(fk),
            ik_many: std::mem::transmute::<*mut c_void, IkManyFn>(ik_many),
            lanes_width,
        }
    }
}

/// Generates, compiles (two at a time; unchanged sources are reused) and loads the C
/// kernels of `which` under `dir`.
pub fn build(dir: &Path, which: &[(ChainId, usize)]) -> Vec<CKernel> {
    build_with(dir, which, "")
}

/// The directory of the C libraries of one bench (`name`): `$HMD_BENCH_C_DIR/name` where
/// that variable is set (libraries built beforehand and carried to another machine, as
/// `scripts/device_bench` does), else `CARGO_TARGET_TMPDIR/name`.
#[allow(dead_code)] // not every bench uses it
pub fn dir(name: &str) -> PathBuf {
    match std::env::var_os("HMD_BENCH_C_DIR") {
        Some(d) => PathBuf::from(d).join(name),
        None => Path::new(env!("CARGO_TARGET_TMPDIR")).join(name),
    }
}

/// The C file and the shared library of a chain/order whose source is `src`: named by
/// the source's hash, so that a library is reused while its source is unchanged.
fn paths(dir: &Path, chain: ChainId, order: usize, src: &str) -> (PathBuf, PathBuf) {
    let stem = format!("{}_o{order}_{:016x}", chain.name(), hash(src));
    (
        dir.join(format!("{stem}.c")),
        dir.join(format!("lib{stem}.so")),
    )
}

/// The shared library [`build_with`] makes (or reuses) for a chain/order and `defines`.
#[allow(dead_code)] // not every bench uses it
pub fn library_path(dir: &Path, chain: ChainId, order: usize, defines: &str) -> PathBuf {
    paths(dir, chain, order, &source(chain, order, defines)).1
}

/// [`build`] with `defines` before each header (`{UP}` stands for its prefix in capitals),
/// e.g. `#define {UP}_NO_DISPATCH`.
#[allow(dead_code)] // not every bench uses it
pub fn build_with(dir: &Path, which: &[(ChainId, usize)], defines: &str) -> Vec<CKernel> {
    std::fs::create_dir_all(dir).expect("create C build dir");
    let jobs: Vec<(ChainId, usize, String, PathBuf, PathBuf)> = which
        .iter()
        .map(|&(chain, order)| {
            let src = source(chain, order, defines);
            let (c_file, so) = paths(dir, chain, order, &src);
            (chain, order, src, c_file, so)
        })
        .collect();
    // Several tests (threads or processes) may want the same library at once: the first
    // takes the library's lock file and builds it; another finds the lock taken, builds
    // its other libraries first, then waits for that one and reuses it (a header takes a
    // minute to compile on a slow CI machine). Each build writes and compiles its own
    // files and the rename publishes the library whole, so a lock that cannot be taken
    // (a file system without locks) costs a duplicate build, never a torn library.
    let queue: std::sync::Mutex<std::collections::VecDeque<_>> = std::sync::Mutex::new(
        jobs.iter()
            .filter(|j| !j.4.exists())
            .map(|j| (j, false))
            .collect(),
    );
    std::thread::scope(|s| {
        for _ in 0..2 {
            s.spawn(|| loop {
                let Some((job, deferred)) = queue.lock().unwrap().pop_front() else {
                    break;
                };
                let (_, _, src, c_file, so) = job;
                let lock_file = std::fs::File::create(so.with_extension("lock"));
                let lock = match lock_file {
                    Ok(f) if deferred => f.lock().map(|()| f),
                    Ok(f) => match f.try_lock() {
                        Ok(()) => Ok(f),
                        Err(std::fs::TryLockError::WouldBlock) => {
                            queue.lock().unwrap().push_back((job, true));
                            continue;
                        }
                        Err(std::fs::TryLockError::Error(e)) => Err(e),
                    },
                    Err(e) => Err(e),
                };
                if so.exists() {
                    continue;
                }
                let tag = unique_tag();
                let c_tmp = c_file.with_extension(format!("{tag}.c"));
                let so_tmp = so.with_extension(format!("{tag}.so"));
                std::fs::write(&c_tmp, src).expect("write C source");
                compile(&c_tmp, &so_tmp);
                std::fs::rename(&so_tmp, so).expect("rename library");
                // Keep the source beside the library for reading; a failure here is harmless.
                let _ = std::fs::rename(&c_tmp, c_file);
                drop(lock);
            });
        }
    });
    jobs.iter()
        .map(|(c, o, _, _, so)| load(so, *c, *o))
        .collect()
}

/// A name part no other build, in this process or another, is using at the same time.
fn unique_tag() -> String {
    static COUNT: std::sync::atomic::AtomicUsize = std::sync::atomic::AtomicUsize::new(0);
    let n = COUNT.fetch_add(1, std::sync::atomic::Ordering::Relaxed);
    format!("tmp{}_{n}", std::process::id())
}
