//! The kernel ABI: one typed description per kernel kind of its C/Rust signature, from
//! which every consumer prints (the tracer's inputs and outputs, C prototypes, length and
//! offset macros, Rust array types, FFI bindings, the macros' typed wrappers, banners).
//!
//! A [`Signature`] is the parameters of one kernel in signature order; an [`AbiParam`] has
//! a name, a [`Role`], a [`ScalarType`] and a flat layout: named [`Axis`]es, row major
//! (the last axis varies fastest). Adding a kernel kind is one new constructor here (and
//! its tracing); the emitters iterate over descriptions.
//!
//! ```
//! use hmd_codegen::abi::Signature;
//! let ik = Signature::ik(4, false);
//! let joints = ik.param("joints").unwrap();
//! assert_eq!(joints.layout(), "branch(2) x joint(3) x part(2) x coefficient(4)");
//! assert_eq!(joints.len(), 48);
//! // Branch 1, joint 2, dual part, coefficient 3.
//! assert_eq!(joints.offset(&[1, 2, 1, 3]), Some(((1 * 3 + 2) * 2 + 1) * 4 + 3));
//! ```

use crate::sym::ScalarType;
use crate::{Axes, RobotKind, OPW_PARAMS_LEN};
use proc_macro2::{Ident, Literal, Span, TokenStream};
use quote::quote;

/// Whether the kernel reads or writes a parameter.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Role {
    /// Read only (`const T *`, `&[T; N]`).
    Input,
    /// Written (`T *`, `&mut [T; N]`).
    Output,
}

/// One named axis of a flat layout.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub struct Axis {
    /// Name (`coefficient`).
    pub name: &'static str,
    /// Index name, the parameter of the `_AT` macros (`k`).
    pub index: &'static str,
    /// Number of entries.
    pub len: usize,
}

/// One parameter of a kernel: name, role, scalar type and flat layout.
#[derive(Clone, Debug, PartialEq, Eq)]
pub struct AbiParam {
    name: &'static str,
    role: Role,
    scalar: ScalarType,
    axes: Vec<Axis>,
    macro_name: &'static str,
    at_macro: Option<&'static str>,
    doc: &'static str,
}

impl AbiParam {
    /// The parameter name (C and Rust).
    pub fn name(&self) -> &'static str {
        self.name
    }

    /// Input or output.
    pub fn role(&self) -> Role {
        self.role
    }

    /// Scalar type of the elements.
    pub fn scalar(&self) -> ScalarType {
        self.scalar
    }

    /// The axes, outermost first.
    pub fn axes(&self) -> &[Axis] {
        &self.axes
    }

    /// Number of scalars (the product of the axis lengths).
    pub fn len(&self) -> usize {
        self.axes.iter().map(|a| a.len).product()
    }

    /// Whether the layout holds no scalar.
    pub fn is_empty(&self) -> bool {
        self.len() == 0
    }

    /// Flat (row-major) offset of the element at `index` (one entry per axis), `None` if
    /// the number of indices or one of them is out of range.
    pub fn offset(&self, index: &[usize]) -> Option<usize> {
        if index.len() != self.axes.len() {
            return None;
        }
        let mut o = 0;
        for (i, a) in index.iter().zip(&self.axes) {
            if *i >= a.len {
                return None;
            }
            o = o * a.len + i;
        }
        Some(o)
    }

    /// `name(len) x name(len) ...`.
    pub fn layout(&self) -> String {
        let axes: Vec<String> = self
            .axes
            .iter()
            .map(|a| format!("{}({})", a.name, a.len))
            .collect();
        axes.join(" x ")
    }

    /// Name of the length macro without the prefix (`TARGET_LEN`).
    pub fn len_macro(&self) -> String {
        format!("{}_LEN", self.macro_name)
    }

    /// Name of the offset macro without the prefix (`TARGET_AT`), if it has one.
    pub fn at_macro(&self) -> Option<&'static str> {
        self.at_macro
    }

    /// What the buffer holds (one line).
    pub fn doc(&self) -> &'static str {
        self.doc
    }

    /// The C parameter `const double *R name`, `R` the restrict spelling (may be empty).
    pub fn c_param(&self, restrict: &str) -> String {
        let r = if restrict.is_empty() {
            String::new()
        } else {
            format!("{restrict} ")
        };
        let c = if self.role == Role::Input {
            "const "
        } else {
            ""
        };
        format!("{c}{} *{r}{}", c_scalar(self.scalar), self.name)
    }

    /// The Rust element type tokens (`f64`, `u32`).
    pub fn rust_scalar(&self) -> TokenStream {
        rust_scalar(self.scalar)
    }

    /// The Rust parameter type `&[f64; N]` or `&mut [u32; N]`.
    pub fn rust_type(&self) -> TokenStream {
        let (t, n) = (self.rust_scalar(), Literal::usize_unsuffixed(self.len()));
        match self.role {
            Role::Input => quote!(&[#t; #n]),
            Role::Output => quote!(&mut [#t; #n]),
        }
    }

    /// The Rust raw-pointer type of the C function (`*const f64`, `*mut u32`).
    pub fn rust_pointer(&self) -> TokenStream {
        let t = self.rust_scalar();
        match self.role {
            Role::Input => quote!(*const #t),
            Role::Output => quote!(*mut #t),
        }
    }
}

impl AbiParam {
    /// Whether a batch call passes this buffer once, shared by every item (the runtime
    /// `axes` or OPW `params`), rather than once per item back to back.
    pub fn shared_in_batch(&self) -> bool {
        self.name == "axes" || self.name == "params"
    }

    /// The name of the buffer in a batch call (`targets` for `target`; the others keep
    /// their name).
    pub fn batch_name(&self) -> &'static str {
        match self.name {
            "target" => "targets",
            n => n,
        }
    }

    /// The C parameter of a batch call: `const double *R targets` (per-item buffers hold
    /// `n x len` elements back to back; shared ones are as in the single call).
    pub fn c_batch_param(&self, restrict: &str) -> String {
        let single = self.c_param(restrict);
        let from = format!(
            "*{}",
            if restrict.is_empty() {
                String::new()
            } else {
                format!("{restrict} ")
            }
        );
        let (head, _) = single.rsplit_once(&from).expect("a pointer parameter");
        format!("{head}{from}{}", self.batch_name())
    }

    /// The Rust parameter type of a batch call: `&[[f64; N]]` or `&mut [[u32; N]]` for a
    /// per-item buffer, the single-call type for a shared one.
    pub fn rust_batch_type(&self) -> TokenStream {
        if self.shared_in_batch() {
            return self.rust_type();
        }
        let (t, n) = (self.rust_scalar(), Literal::usize_unsuffixed(self.len()));
        match self.role {
            Role::Input => quote!(&[[#t; #n]]),
            Role::Output => quote!(&mut [[#t; #n]]),
        }
    }
}

/// The C spelling of a scalar type.
pub fn c_scalar(t: ScalarType) -> &'static str {
    match t {
        ScalarType::F64 => "double",
        ScalarType::F32 => "float",
        ScalarType::U32 => "uint32_t",
    }
}

/// The Rust spelling of a scalar type.
pub fn rust_scalar(t: ScalarType) -> TokenStream {
    match t {
        ScalarType::F64 => quote!(f64),
        ScalarType::F32 => quote!(f32),
        ScalarType::U32 => quote!(u32),
    }
}

/// The kernel kinds of a 3C chain or an OPW arm.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum KernelKind {
    /// Inverse kinematics, both branches with status.
    Ik,
    /// Forward kinematics.
    Fk,
    /// The Main Theorem's axis conditions on runtime axes.
    CheckAxes,
    /// The conditions of `hmd_runtime::OpwArm::new` on runtime OPW parameters
    /// (`hmd_runtime::opw_params_flags`).
    CheckParams,
    /// The estimated relative error of each IK branch's least accurate coefficient (the
    /// quantity the status bits are decided on), for a controller that slows down before
    /// the error grows.
    IkError,
    /// The inverse with a running error bound (`Chain3C::inverse_tracked_raw`,
    /// `OpwArm::inverse_tracked_raw`): joints, the status decided on the bound, and the
    /// bound per branch. Not in a header or module by default (about 4.5 times the
    /// operations of `Ik`): see
    /// [`EmitOptions::tracked`](crate::EmitOptions::tracked).
    IkTracked,
}

impl KernelKind {
    /// The kinds a header or module for `axes` holds, in order.
    pub fn for_axes(axes: &Axes) -> &'static [KernelKind] {
        match axes {
            Axes::Constant(_) => &[KernelKind::Ik, KernelKind::Fk, KernelKind::IkError],
            Axes::Opw(_) => &[KernelKind::Ik, KernelKind::Fk, KernelKind::IkError],
            Axes::OpwRuntime => &[
                KernelKind::Ik,
                KernelKind::Fk,
                KernelKind::CheckParams,
                KernelKind::IkError,
            ],
            Axes::Runtime => &[
                KernelKind::Ik,
                KernelKind::Fk,
                KernelKind::CheckAxes,
                KernelKind::IkError,
            ],
        }
    }

    /// The C function name after the prefix and `_` (`ik`).
    pub fn c_suffix(self) -> &'static str {
        match self {
            KernelKind::Ik => "ik",
            KernelKind::Fk => "fk",
            KernelKind::CheckAxes => "check_axes",
            KernelKind::CheckParams => "check_params",
            KernelKind::IkError => "ik_error",
            KernelKind::IkTracked => "ik_tracked",
        }
    }

    /// The Rust function name (`ik_flat`).
    pub fn rust_name(self) -> &'static str {
        match self {
            KernelKind::Ik => "ik_flat",
            KernelKind::Fk => "fk_flat",
            KernelKind::CheckAxes => "check_axes_flat",
            KernelKind::CheckParams => "check_params_flat",
            KernelKind::IkError => "ik_error_flat",
            KernelKind::IkTracked => "ik_tracked_flat",
        }
    }

    /// [`KernelKind::signature`] with the floating-point buffers in `real` (`F32`:
    /// `float` / `f32` buffers, same layouts).
    pub fn signature_for(self, k: usize, axes: &Axes, real: ScalarType) -> Signature {
        self.signature(k, axes).with_real(real)
    }

    /// The signature of this kind at `k` coefficients for `axes` (`f64` buffers).
    pub fn signature(self, k: usize, axes: &Axes) -> Signature {
        let runtime = axes.is_runtime();
        if axes.robot() == RobotKind::Opw {
            return match self {
                KernelKind::Ik => Signature::opw_ik(k, runtime),
                KernelKind::Fk => Signature::opw_fk(k, runtime),
                KernelKind::CheckParams => Signature::check_params(),
                KernelKind::IkError => Signature::opw_ik_error(k, runtime),
                KernelKind::IkTracked => Signature::opw_ik_tracked(k, runtime),
                // Not a kernel of an OPW arm (`for_axes` does not list it): the 3C
                // signature, which `kernels::kernel` refuses to trace for an OPW spec.
                KernelKind::CheckAxes => Signature::check_axes(),
            };
        }
        match self {
            KernelKind::Ik => Signature::ik(k, runtime),
            KernelKind::Fk => Signature::fk(k, runtime),
            KernelKind::CheckAxes => Signature::check_axes(),
            // Not a kernel of a 3C chain (`for_axes` does not list it): the OPW
            // signature, which `kernels::kernel` refuses to trace for a 3C spec.
            KernelKind::CheckParams => Signature::check_params(),
            KernelKind::IkError => Signature::ik_error(k, runtime),
            KernelKind::IkTracked => Signature::ik_tracked(k, runtime),
        }
    }
}

/// The parameters of one kernel, in signature order (inputs first).
#[derive(Clone, Debug, PartialEq, Eq)]
pub struct Signature {
    kind: KernelKind,
    params: Vec<AbiParam>,
    doc: &'static str,
}

fn ax(name: &'static str, len: usize) -> Axis {
    let index = if name == "coefficient" { "k" } else { name };
    Axis { name, index, len }
}

/// An HMD number: part (re, du) x coefficient (K).
fn hmd_axes(k: usize) -> [Axis; 2] {
    [ax("part", 2), ax("coefficient", k)]
}

fn axes_param() -> AbiParam {
    AbiParam {
        name: "axes",
        role: Role::Input,
        scalar: ScalarType::F64,
        axes: vec![ax("joint", 3), ax("coordinate", 6)],
        macro_name: "AXES",
        at_macro: None,
        doc: "the joint lines base to tip, coordinates [direction[3], moment[3]]",
    }
}

fn opw_params_param() -> AbiParam {
    AbiParam {
        name: "params",
        role: Role::Input,
        scalar: ScalarType::F64,
        axes: vec![ax("parameter", OPW_PARAMS_LEN)],
        macro_name: "PARAMS",
        at_macro: None,
        doc: "the OPW parameters [a1, a2, b, c1, c2, c3, c4, offset[6], sign_correction[6]], offsets in (-pi, pi], signs +1 or -1",
    }
}

fn target_param(role: Role, k: usize) -> AbiParam {
    let mut axes = vec![ax("row", 3), ax("col", 3)];
    axes.extend(hmd_axes(k));
    AbiParam {
        name: "target",
        role,
        scalar: ScalarType::F64,
        axes,
        macro_name: "TARGET",
        at_macro: Some("TARGET_AT"),
        doc: "the 3 x 3 dual tensor of the tip, row major; part 0 re, 1 du",
    }
}

fn fk_joints_param(k: usize) -> AbiParam {
    let mut axes = vec![ax("joint", 3)];
    axes.extend(hmd_axes(k));
    AbiParam {
        name: "joints",
        role: Role::Input,
        scalar: ScalarType::F64,
        axes,
        macro_name: "FK_JOINTS",
        at_macro: Some("FK_JOINT_AT"),
        doc: "one joint's hyper-state per joint; re: angle, du: translation along the joint line",
    }
}

/// The per-branch error estimate output.
fn error_param(doc: &'static str) -> AbiParam {
    AbiParam {
        name: "error",
        role: Role::Output,
        scalar: ScalarType::F64,
        axes: vec![ax("branch", 2)],
        macro_name: "ERROR",
        at_macro: None,
        doc,
    }
}

/// The IK's outputs: both branches' joints and their status words.
fn ik_outputs(k: usize) -> [AbiParam; 2] {
    let mut joints = vec![ax("branch", 2), ax("joint", 3)];
    joints.extend(hmd_axes(k));
    [
        AbiParam {
            name: "joints",
            role: Role::Output,
            scalar: ScalarType::F64,
            axes: joints,
            macro_name: "JOINTS",
            at_macro: Some("IK_JOINT_AT"),
            doc: "both branches of every joint's hyper-state, branch 0 the primary solution",
        },
        AbiParam {
            name: "status",
            role: Role::Output,
            scalar: ScalarType::U32,
            axes: vec![ax("branch", 2)],
            macro_name: "STATUS",
            at_macro: None,
            doc: "one word per branch, bits REACHABLE 1, REGULAR 2, NONDEGENERATE 4, FINITE 8",
        },
    ]
}

impl Signature {
    /// `[axes,] target -> joints, status`: the inverse of a 3C chain at `k` coefficients.
    pub fn ik(k: usize, runtime_axes: bool) -> Signature {
        let mut params: Vec<AbiParam> = runtime_axes.then(axes_param).into_iter().collect();
        params.push(target_param(Role::Input, k));
        params.extend(ik_outputs(k));
        Signature {
            kind: KernelKind::Ik,
            params,
            doc: "Inverse kinematics: both branches of every joint's hyper-state and their status.",
        }
    }

    /// `[axes,] target -> error`: the IK's error estimate per branch.
    pub fn ik_error(k: usize, runtime_axes: bool) -> Signature {
        let mut params: Vec<AbiParam> = runtime_axes.then(axes_param).into_iter().collect();
        params.push(target_param(Role::Input, k));
        params.push(error_param("per branch, the estimated relative error of its least accurate coefficient (valid branches: at most 1e-9, 1e-3 for float kernels; inf or NaN where singular)"));
        Signature {
            kind: KernelKind::IkError,
            params,
            doc: "Error estimate of the inverse kinematics: per branch, the relative error bound its status bits are decided on.",
        }
    }

    /// `[axes,] target -> joints, status, error`: the inverse with a running error bound
    /// (`Chain3C::inverse_tracked_raw`): the joints of `ik`, the status decided on the
    /// bound, and the bound per branch.
    pub fn ik_tracked(k: usize, runtime_axes: bool) -> Signature {
        let mut params: Vec<AbiParam> = runtime_axes.then(axes_param).into_iter().collect();
        params.push(target_param(Role::Input, k));
        params.extend(ik_outputs(k));
        params.push(error_param("per branch, the running bound on the relative error of its least accurate coefficient (valid branches: at most 1e-9, 1e-3 for float kernels; inf where singular)"));
        Signature {
            kind: KernelKind::IkTracked,
            params,
            doc: "Inverse kinematics with a running error bound: the joints of ik, their status decided on the bound (fewer accurate branches rejected than by ik's conditioning rule), and the bound per branch; about 4.5 times ik's operations.",
        }
    }

    /// `[axes,] joints -> target`: the forward kinematics of a 3C chain.
    pub fn fk(k: usize, runtime_axes: bool) -> Signature {
        let mut params: Vec<AbiParam> = runtime_axes.then(axes_param).into_iter().collect();
        params.push(fk_joints_param(k));
        params.push(target_param(Role::Output, k));
        Signature {
            kind: KernelKind::Fk,
            params,
            doc: "Forward kinematics: the target tensor of the joints' hyper-states.",
        }
    }

    /// `[params,] target -> joints, status`: the inverse of an OPW arm at `k`
    /// coefficients, all 8 branches in the slots of `hmd_runtime::OpwArm`.
    pub fn opw_ik(k: usize, runtime_params: bool) -> Signature {
        let mut params: Vec<AbiParam> = runtime_params.then(opw_params_param).into_iter().collect();
        params.push(target_param(Role::Input, k));
        params.push(AbiParam {
            name: "joints",
            role: Role::Output,
            scalar: ScalarType::F64,
            axes: vec![ax("branch", 8), ax("joint", 6), ax("coefficient", k)],
            macro_name: "JOINTS",
            at_macro: Some("IK_JOINT_AT"),
            doc: "the joint angles' Taylor coefficients of the 8 branches, slot = 4 shoulder + 2 elbow + wrist (hmd_runtime::OpwArm)",
        });
        params.push(AbiParam {
            name: "status",
            role: Role::Output,
            scalar: ScalarType::U32,
            axes: vec![ax("branch", 8)],
            macro_name: "STATUS",
            at_macro: None,
            doc: "one word per branch, bits REACHABLE 1, REGULAR 2, NONDEGENERATE 4, FINITE 8",
        });
        Signature {
            kind: KernelKind::Ik,
            params,
            doc:
                "Inverse kinematics of the OPW arm: the 8 branches' joint angles and their status.",
        }
    }

    /// `[params,] target -> error`: the error estimate of each of the OPW inverse's 8
    /// branches (`hmd_runtime::OpwArm::error_estimates_raw`).
    pub fn opw_ik_error(k: usize, runtime_params: bool) -> Signature {
        let mut params: Vec<AbiParam> = runtime_params.then(opw_params_param).into_iter().collect();
        params.push(target_param(Role::Input, k));
        params.push(AbiParam {
            axes: vec![ax("branch", 8)],
            ..error_param("per branch slot, the estimated relative error of its least accurate joint coefficient, from the order-0 conditioning measures (valid branches: at most 1e-9; inf where unreachable, singular or the target is not finite); read it with the slot's status word: a branch that is not FINITE is not valid whatever its estimate")
        });
        Signature {
            kind: KernelKind::IkError,
            params,
            doc: "Error estimate of the OPW inverse: per branch slot, the relative error bound its status bits are decided on (hmd_runtime::OpwBranch::error_estimate where the branch is FINITE).",
        }
    }

    /// `[params,] target -> joints, status, error`: the OPW inverse with a running error
    /// bound (`hmd_runtime::OpwArm::inverse_tracked_raw`): the joints of `ik`, the status
    /// decided on the bound, and the bound per branch slot.
    pub fn opw_ik_tracked(k: usize, runtime_params: bool) -> Signature {
        let mut params = Signature::opw_ik(k, runtime_params).params;
        params.push(AbiParam {
            axes: vec![ax("branch", 8)],
            ..error_param("per branch slot, the running bound on the relative error of its least accurate joint coefficient (valid branches: at most 1e-9; inf where not valid by the measures: unreachable, within rounding of a singularity, not finite)")
        });
        Signature {
            kind: KernelKind::IkTracked,
            params,
            doc: "Inverse kinematics of the OPW arm with a running error bound: the joints of ik, their status decided on the bound (fewer accurate branches rejected than by ik's conditioning rule), and the bound per branch slot; about 4.5 times ik's operations.",
        }
    }

    /// `[params,] joints -> target`: the forward kinematics of an OPW arm.
    pub fn opw_fk(k: usize, runtime_params: bool) -> Signature {
        let mut params: Vec<AbiParam> = runtime_params.then(opw_params_param).into_iter().collect();
        params.push(AbiParam {
            name: "joints",
            role: Role::Input,
            scalar: ScalarType::F64,
            axes: vec![ax("joint", 6), ax("coefficient", k)],
            macro_name: "FK_JOINTS",
            at_macro: Some("FK_JOINT_AT"),
            doc: "the six joint angles' Taylor coefficients (revolute joints)",
        });
        params.push(target_param(Role::Output, k));
        Signature {
            kind: KernelKind::Fk,
            params,
            doc:
                "Forward kinematics of the OPW arm: the flange's target tensor of the joint angles.",
        }
    }

    /// `axes -> flags`: the Main Theorem's axis conditions of runtime axes.
    pub fn check_axes() -> Signature {
        Signature {
            kind: KernelKind::CheckAxes,
            params: vec![
                axes_param(),
                AbiParam {
                    name: "flags",
                    role: Role::Output,
                    scalar: ScalarType::U32,
                    axes: vec![ax("word", 1)],
                    macro_name: "AXES_FLAGS",
                    at_macro: None,
                    doc: "one word, bits AXES_UNIT 1, AXES_U1_U2 2, AXES_U2_U3 4",
                },
            ],
            doc: "Axis conditions of the Main Theorem for runtime axes: `flags[0]` is `AXES_VALID` when the lines are unit lines and u2 is parallel to neither u1 nor u3 (call it once per calibration).",
        }
    }

    /// `params -> flags`: the conditions of `OpwArm::new` on runtime OPW parameters.
    pub fn check_params() -> Signature {
        Signature {
            kind: KernelKind::CheckParams,
            params: vec![
                opw_params_param(),
                AbiParam {
                    name: "flags",
                    role: Role::Output,
                    scalar: ScalarType::U32,
                    axes: vec![ax("word", 1)],
                    macro_name: "PARAMS_FLAGS",
                    at_macro: None,
                    doc: "one word, bits PARAMS_FINITE 1, PARAMS_C2 2, PARAMS_FOREARM 4, PARAMS_SIGNS 8",
                },
            ],
            doc: "Conditions of hmd_runtime::OpwArm::new on runtime parameters: `flags[0]` is `PARAMS_VALID` when all 19 values are finite (and the lengths' magnitudes sum to at most 1e50), c2 and sqrt(a2^2 + c3^2) exceed 1e-9 of the lengths' sum and the sign corrections are +1 or -1; a bit not set says which fails (call it once per calibration).",
        }
    }

    /// The same signature with every floating-point parameter in `real` (`F64` or
    /// `F32`; integer parameters are kept).
    pub fn with_real(mut self, real: ScalarType) -> Signature {
        if real.is_float() {
            for p in &mut self.params {
                if p.scalar.is_float() {
                    p.scalar = real;
                }
            }
        }
        self
    }

    /// The kind described.
    pub fn kind(&self) -> KernelKind {
        self.kind
    }

    /// The parameters in signature order.
    pub fn params(&self) -> &[AbiParam] {
        &self.params
    }

    /// The parameter called `name`.
    pub fn param(&self, name: &str) -> Option<&AbiParam> {
        self.params.iter().find(|p| p.name == name)
    }

    /// What the kernel computes (one sentence).
    pub fn doc(&self) -> &'static str {
        self.doc
    }

    /// The C parameter list (`const double *R target, double *R joints, ...`).
    pub fn c_params(&self, restrict: &str) -> String {
        let p: Vec<String> = self.params.iter().map(|p| p.c_param(restrict)).collect();
        p.join(", ")
    }

    /// Whether the kind has a batch entry point (`P_ik_many`, `ik_many`): every kind
    /// but the once-per-calibration `check_axes`.
    pub fn has_batch(&self) -> bool {
        !matches!(self.kind, KernelKind::CheckAxes | KernelKind::CheckParams)
    }

    /// The batch C parameter list: `size_t n` then the parameters in signature order,
    /// shared ones (`axes`) as in the single call, per-item ones under their batch name
    /// holding `n` single-call buffers back to back.
    pub fn c_batch_params(&self, restrict: &str) -> String {
        let mut p = vec!["size_t n".to_string()];
        p.extend(self.params.iter().map(|p| p.c_batch_param(restrict)));
        p.join(", ")
    }

    /// The names of the parameters a batch call shares between its items (`axes`,
    /// `params`), in signature order.
    pub(crate) fn shared_names(&self) -> Vec<&str> {
        self.params
            .iter()
            .filter(|p| p.shared_in_batch())
            .map(|p| p.name())
            .collect()
    }

    /// The per-item parameters of a batch call, in signature order.
    pub fn batched(&self) -> impl Iterator<Item = &AbiParam> {
        self.params.iter().filter(|p| !p.shared_in_batch())
    }

    /// The first per-item input (`targets` of the IK, `joints` of the FK): the buffer whose
    /// length is the batch size `n` that the others must match.
    pub fn batch_leader(&self) -> &AbiParam {
        self.batched()
            .find(|p| p.role == Role::Input)
            .expect("a batched kernel reads a per-item input")
    }

    /// The Rust batch parameter list `targets: &[[f64; 72]], joints: &mut [[f64; 48]], ...`.
    pub fn rust_batch_params(&self) -> TokenStream {
        let p = self.params.iter().map(|p| {
            let (n, t) = (ident(p.batch_name()), p.rust_batch_type());
            quote!(#n: #t)
        });
        quote!(#(#p),*)
    }

    /// The Rust argument list of a batch call (`targets, joints, ...`).
    pub fn rust_batch_args(&self) -> TokenStream {
        let p = self.params.iter().map(|p| ident(p.batch_name()));
        quote!(#(#p),*)
    }

    /// `::hmd_runtime::BatchLengthError::check(..)?;` for every per-item buffer after the
    /// leader: its length must equal the leader's.
    pub fn rust_batch_checks(&self) -> TokenStream {
        let lead = self.batch_leader();
        let (ln, lname) = (ident(lead.batch_name()), lead.batch_name());
        let checks = self.batched().filter(|p| p.name != lead.name).map(|p| {
            let (n, name) = (ident(p.batch_name()), p.batch_name());
            quote!(::hmd_runtime::BatchLengthError::check(#name, #n.len(), #lname, #ln.len())?;)
        });
        quote!(#(#checks)*)
    }

    /// The body of a sequential batch loop calling the single-call function `single`
    /// (an expression path) on each item: `for (..) in a.iter().zip(..) { single(..) }`.
    pub fn rust_batch_loop(&self, single: TokenStream) -> TokenStream {
        let mut items = self.batched();
        let first = items.next().expect("a batched buffer");
        let iter = |p: &AbiParam| {
            let n = ident(p.batch_name());
            match p.role {
                Role::Input => quote!(#n.iter()),
                Role::Output => quote!(#n.iter_mut()),
            }
        };
        let mut chain = iter(first);
        let mut pat = {
            let n = ident(first.name);
            quote!(#n)
        };
        for p in items {
            let (it, n) = (iter(p), ident(p.name));
            chain = quote!(#chain.zip(#it));
            pat = quote!((#pat, #n));
        }
        let args = self.params.iter().map(|p| {
            if p.shared_in_batch() {
                ident(p.batch_name())
            } else {
                ident(p.name)
            }
        });
        quote! {
            for #pat in #chain {
                #single(#(#args),*);
            }
        }
    }

    /// The body of a parallel batch: the checked buffers cut into `threads` chunks (0:
    /// `std::thread::available_parallelism`), each run by `seq` (an expression path to the
    /// sequential batch function over the same parameters) on a scoped thread; one thread
    /// or one chunk runs on the caller's thread.
    pub fn rust_batch_par(&self, seq: TokenStream) -> TokenStream {
        let lead = ident(self.batch_leader().batch_name());
        let mut items = self.batched();
        let first = items.next().expect("a batched buffer");
        let chunks = |p: &AbiParam| {
            let n = ident(p.batch_name());
            match p.role {
                Role::Input => quote!(#n.chunks(chunk)),
                Role::Output => quote!(#n.chunks_mut(chunk)),
            }
        };
        let mut chain = chunks(first);
        let mut pat = {
            let n = ident(first.batch_name());
            quote!(#n)
        };
        for p in items {
            let (it, n) = (chunks(p), ident(p.batch_name()));
            chain = quote!(#chain.zip(#it));
            pat = quote!((#pat, #n));
        }
        let args = self.rust_batch_args();
        quote! {
            let n = #lead.len();
            let threads = if threads == 0 {
                ::hmd_runtime::__thread::available_parallelism().map_or(1, |t| t.get())
            } else {
                threads
            };
            if threads <= 1 || n <= 1 {
                return #seq(#args);
            }
            let chunk = n.div_ceil(threads);
            ::hmd_runtime::__thread::scope(|s| {
                for #pat in #chain {
                    s.spawn(move || #seq(#args));
                }
            });
            Ok(())
        }
    }

    /// The Rust parameter list `target: &[f64; 72], joints: &mut [f64; 48], ...`.
    pub fn rust_params(&self) -> TokenStream {
        let p = self.params.iter().map(|p| {
            let (n, t) = (ident(p.name), p.rust_type());
            quote!(#n: #t)
        });
        quote!(#(#p),*)
    }

    /// The Rust argument list `target, joints, ...` (the parameters passed on).
    pub fn rust_args(&self) -> TokenStream {
        let p = self.params.iter().map(|p| ident(p.name));
        quote!(#(#p),*)
    }

    /// Rust bindings of the C function `c_name`: an `extern "C"` declaration inside a
    /// module `sys` is the caller's; this gives the safe wrapper `pub fn rust_name(..)`
    /// whose array types fix the lengths, calling `sys::c_name`.
    pub(crate) fn rust_ffi(&self, c_name: &str) -> (TokenStream, TokenStream) {
        let f = ident(c_name);
        let raw = self.params.iter().map(|p| {
            let (n, t) = (ident(p.name), p.rust_pointer());
            quote!(#n: #t)
        });
        let raw_doc = format!(" `{c_name}` of the C header (raw pointers; use the safe wrapper).");
        let decl = quote!(#[doc = #raw_doc] pub fn #f(#(#raw),*););
        let params = self.rust_params();
        let ptrs = self.params.iter().map(|p| {
            let n = ident(p.name);
            match p.role {
                Role::Input => quote!(#n.as_ptr()),
                Role::Output => quote!(#n.as_mut_ptr()),
            }
        });
        let doc = format!(
            " {} (C `{c_name}`; the array types fix the lengths)",
            self.doc
        );
        let wrapper = quote! {
            #[doc = #doc]
            pub fn #f(#params) {
                // The arrays have the lengths of the C function's buffers and, being
                // distinct borrows, do not overlap (the C parameters are restrict).
                unsafe { sys::#f(#(#ptrs),*) }
            }
        };
        (decl, wrapper)
    }
}

impl Signature {
    /// Rust bindings of the C batch function `c_name` (`P_ik_many`): the `extern "C"`
    /// declaration and a safe wrapper over slices of single-call arrays, lengths checked
    /// ([`hmd_runtime::BatchLengthError`]) before the call.
    pub(crate) fn rust_ffi_batch(&self, c_name: &str) -> (TokenStream, TokenStream) {
        let f = ident(c_name);
        let raw = self.params.iter().map(|p| {
            let (n, t) = (ident(p.batch_name()), p.rust_pointer());
            quote!(#n: #t)
        });
        let raw_doc = format!(" `{c_name}` of the C header (raw pointers; use the safe wrapper).");
        let decl = quote!(#[doc = #raw_doc] pub fn #f(n: usize, #(#raw),*););
        let params = self.rust_batch_params();
        let checks = self.rust_batch_checks();
        let lead = ident(self.batch_leader().batch_name());
        let ptrs = self.params.iter().map(|p| {
            let n = ident(p.batch_name());
            match (p.role, p.shared_in_batch()) {
                (Role::Input, true) => quote!(#n.as_ptr()),
                (Role::Output, true) => quote!(#n.as_mut_ptr()),
                (Role::Input, false) => quote!(#n.as_ptr().cast()),
                (Role::Output, false) => quote!(#n.as_mut_ptr().cast()),
            }
        });
        let doc = format!(
            " Batch: {} (C `{c_name}`; every per-item slice as long as `{}`, else the error names it)",
            self.doc,
            self.batch_leader().batch_name()
        );
        let wrapper = quote! {
            #[doc = #doc]
            pub fn #f(#params) -> ::core::result::Result<(), ::hmd_runtime::BatchLengthError> {
                #checks
                // SAFETY: every per-item slice holds `n` arrays of the single call's length
                // back to back (contiguous, checked above), the shared buffers have their
                // fixed lengths, and distinct borrows do not overlap (the C parameters are
                // restrict).
                unsafe { sys::#f(#lead.len(), #(#ptrs),*) }
                Ok(())
            }
        };
        (decl, wrapper)
    }
}

fn ident(s: &str) -> Ident {
    Ident::new(s, Span::call_site())
}
