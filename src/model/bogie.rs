//! The Cooperrider bogie as a vector field x' = f(x, v) with the running speed v [m/s]
//! as parameter (docs/model.md, "Equations"; the paper's eq. 1):
//!
//! ```text
//! m q1'' = -2 D2 q1' - 2 k4 q1 - 2 [Fx(w1) + Fx(w2)] - FT(q1 + h a q2) - FT(q1 - h a q2)
//! I q2'' = -k6 q2 - 2 h a [Fx(w1) - Fx(w2)] - 2 a [Fy(w1) + Fy(w2)]
//!          - h a [FT(q1 + h a q2) - FT(q1 - h a q2)]
//! ```
//!
//! State x = (q1 [m], q2 [rad], q1' [m/s], q2' [rad/s]). The Jacobian and df/dv are
//! analytic: one pass computes the forces and their gradients with respect to
//! z = (q1, q2, q1', q2', v) by the chain rule through the creepages.

use super::creep::{CreepForce, CreepLaw};
use super::flange::{flange_force, flange_force_on};
use super::params::BogieParams;
use continuation::{Piece, VectorField};
use nalgebra::DMatrix;

/// Gradient with respect to z = (q1, q2, q1', q2', v).
type Grad = [f64; 5];

/// The bogie model at given parameters.
#[derive(Debug, Clone, PartialEq)]
pub struct Bogie {
    params: BogieParams,
    /// h a, lambda / r0, 1 / m, 1 / I: what the equations multiply by, computed once
    /// (an evaluation then multiplies where the printed equations divide; divisions
    /// were much of the time of `evaluate`, the hottest function of a branch).
    ha: f64,
    lr: f64,
    inv_m: f64,
    inv_i: f64,
    creep: CreepLaw,
}

/// The contact quantities at one state, for inspection and tests.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Contact {
    /// Creepages (xi_x1, xi_y1, xi_x2, xi_y2) of the front (1) and rear (2) wheelsets.
    pub creepages: [f64; 4],
    /// Creep forces of the front wheelset.
    pub creep1: CreepForce,
    /// Creep forces of the rear wheelset.
    pub creep2: CreepForce,
    /// (F_T, F_T') at the front wheelset, argument q1 + h a q2.
    pub flange_front: (f64, f64),
    /// (F_T, F_T') at the rear wheelset, argument q1 - h a q2.
    pub flange_rear: (f64, f64),
}

/// The parts of f that are affine in the state and in the suspension parameters:
///
/// ```text
/// f(x; k4, D2, k6) = K x + k4 A_k4 x + D2 A_D2 x + k6 A_k6 x + n(x)
/// ```
///
/// with K the kinematics (q1' and q2' as the first two rows) and n(x) the creep and
/// flange forces, which appear in `nonlinear_rows` only. Intrusive (Galerkin) chaos is
/// built from this, so that it cannot drift from the equations above.
#[derive(Debug, Clone, PartialEq)]
pub struct AffineParts {
    /// K.
    pub kinematics: DMatrix<f64>,
    /// (parameter name, A_q) for the suspension parameters k4, D2, k6.
    pub suspension: Vec<(&'static str, DMatrix<f64>)>,
    /// The rows of f where n(x) is not zero.
    pub nonlinear_rows: Vec<usize>,
}

impl Bogie {
    /// The model with the given parameters.
    pub fn new(params: BogieParams) -> Self {
        Self {
            ha: params.h * params.a,
            lr: params.lambda / params.r0,
            inv_m: 1.0 / params.m,
            inv_i: 1.0 / params.inertia,
            creep: CreepLaw::new(&params),
            params,
        }
    }

    /// The parameters.
    pub fn params(&self) -> &BogieParams {
        &self.params
    }

    /// The affine parts of f at these parameters (m and I enter A_q as 1/m, 1/I).
    pub fn affine_parts(&self) -> AffineParts {
        let p = &self.params;
        let mut kinematics = DMatrix::zeros(4, 4);
        kinematics[(0, 2)] = 1.0;
        kinematics[(1, 3)] = 1.0;
        let entry = |r: usize, c: usize, a: f64| {
            let mut m = DMatrix::zeros(4, 4);
            m[(r, c)] = a;
            m
        };
        AffineParts {
            kinematics,
            suspension: vec![
                ("k4", entry(2, 0, -2.0 / p.m)),
                ("D2", entry(2, 2, -2.0 / p.m)),
                ("k6", entry(3, 1, -1.0 / p.inertia)),
            ],
            nonlinear_rows: vec![2, 3],
        }
    }

    /// Creepages with their gradients.
    fn creepages(&self, x: &[f64], v: f64) -> ([f64; 4], [Grad; 4]) {
        let a = self.params.a;
        let (q1, q2, q1d, q2d) = (x[0], x[1], x[2], x[3]);
        let (ha, lr) = (self.ha, self.lr);
        let iv = 1.0 / v;
        let iv2 = iv * iv;
        let (front, rear) = (q1d + ha * q2d, q1d - ha * q2d);
        let yaw = a * q2d * iv;
        let xi = [
            front * iv - q2,
            yaw + lr * (q1 + ha * q2),
            rear * iv - q2,
            yaw + lr * (q1 - ha * q2),
        ];
        let grad = [
            [0.0, -1.0, iv, ha * iv, -front * iv2],
            [lr, lr * ha, 0.0, a * iv, -yaw * iv],
            [0.0, -1.0, iv, -ha * iv, -rear * iv2],
            [lr, -lr * ha, 0.0, a * iv, -yaw * iv],
        ];
        (xi, grad)
    }

    /// Creepages, creep and flange forces at state x and speed v.
    pub fn contact(&self, x: &[f64], v: f64) -> Contact {
        let p = &self.params;
        let ha = self.ha;
        let (xi, _) = self.creepages(x, v);
        Contact {
            creepages: xi,
            creep1: self.creep.force(xi[0], xi[1]),
            creep2: self.creep.force(xi[2], xi[3]),
            flange_front: flange_force(x[0] + ha * x[1], p),
            flange_rear: flange_force(x[0] - ha * x[1], p),
        }
    }

    /// Which wheelsets (front, rear) a piece puts in flange contact (the switching
    /// functions of [`VectorField::switching`]).
    fn contact_of(piece: Piece) -> [bool; 2] {
        [
            piece.side(0) || piece.side(1),
            piece.side(2) || piece.side(3),
        ]
    }

    /// f(x, v) and, if `grad` is given, its rows' gradients with respect to z; the
    /// flange laws of the wheelsets in `contact` (None: of the state's own piece).
    fn evaluate(
        &self,
        x: &[f64],
        v: f64,
        f: &mut [f64],
        grad: Option<&mut [Grad; 4]>,
        contact: Option<[bool; 2]>,
    ) {
        let p = &self.params;
        let (ha, inv_m, inv_i) = (self.ha, self.inv_m, self.inv_i);
        let (q1, q2, q1d, q2d) = (x[0], x[1], x[2], x[3]);
        let (xi, dxi) = self.creepages(x, v);
        let c1 = self.creep.force(xi[0], xi[1]);
        let c2 = self.creep.force(xi[2], xi[3]);
        let (w1, w2) = (q1 + ha * q2, q1 - ha * q2);
        let [in1, in2] = contact.unwrap_or([w1.abs() >= p.b, w2.abs() >= p.b]);
        let (ft1, dft1) = flange_force_on(in1, w1, p);
        let (ft2, dft2) = flange_force_on(in2, w2, p);
        f[0] = q1d;
        f[1] = q2d;
        f[2] = (-2.0 * p.d2 * q1d - 2.0 * p.k4 * q1 - 2.0 * (c1.fx + c2.fx) - ft1 - ft2) * inv_m;
        f[3] = (-p.k6 * q2
            - 2.0 * ha * (c1.fx - c2.fx)
            - 2.0 * p.a * (c1.fy + c2.fy)
            - ha * (ft1 - ft2))
            * inv_i;
        let Some(g) = grad else { return };
        let chain = |d: [f64; 2], gx: &Grad, gy: &Grad| -> Grad {
            std::array::from_fn(|k| d[0] * gx[k] + d[1] * gy[k])
        };
        let (dfx1, dfy1) = (
            chain(c1.dfx, &dxi[0], &dxi[1]),
            chain(c1.dfy, &dxi[0], &dxi[1]),
        );
        let (dfx2, dfy2) = (
            chain(c2.dfx, &dxi[2], &dxi[3]),
            chain(c2.dfy, &dxi[2], &dxi[3]),
        );
        // d(q1 +- h a q2)/dz
        let darg1: Grad = [1.0, ha, 0.0, 0.0, 0.0];
        let darg2: Grad = [1.0, -ha, 0.0, 0.0, 0.0];
        g[0] = [0.0, 0.0, 1.0, 0.0, 0.0];
        g[1] = [0.0, 0.0, 0.0, 1.0, 0.0];
        for k in 0..5 {
            let spring_q1 = if k == 0 { 2.0 * p.k4 } else { 0.0 };
            let damper = if k == 2 { 2.0 * p.d2 } else { 0.0 };
            let spring_q2 = if k == 1 { p.k6 } else { 0.0 };
            let (ft1k, ft2k) = (dft1 * darg1[k], dft2 * darg2[k]);
            g[2][k] = (-damper - spring_q1 - 2.0 * (dfx1[k] + dfx2[k]) - ft1k - ft2k) * inv_m;
            g[3][k] = (-spring_q2
                - 2.0 * ha * (dfx1[k] - dfx2[k])
                - 2.0 * p.a * (dfy1[k] + dfy2[k])
                - ha * (ft1k - ft2k))
                * inv_i;
        }
    }
}

impl VectorField for Bogie {
    fn dim(&self) -> usize {
        4
    }

    fn eval(&self, x: &[f64], v: f64, f: &mut [f64]) {
        self.evaluate(x, v, f, None, None);
    }

    fn jacobian(&self, x: &[f64], v: f64, jac: &mut DMatrix<f64>) {
        let mut f = [0.0; 4];
        let mut g = [[0.0; 5]; 4];
        self.evaluate(x, v, &mut f, Some(&mut g), None);
        for r in 0..4 {
            for c in 0..4 {
                jac[(r, c)] = g[r][c];
            }
        }
    }

    fn dfdp(&self, x: &[f64], v: f64, fp: &mut [f64]) {
        let mut f = [0.0; 4];
        let mut g = [[0.0; 5]; 4];
        self.evaluate(x, v, &mut f, Some(&mut g), None);
        for r in 0..4 {
            fp[r] = g[r][4];
        }
    }

    fn eval_with_derivatives(
        &self,
        x: &[f64],
        v: f64,
        f: &mut [f64],
        jac: &mut DMatrix<f64>,
        fp: &mut [f64],
    ) {
        self.eval_with_derivatives_in(None, x, v, f, jac, fp);
    }

    /// Four switching functions, linear in the state: x_w - b and -x_w - b for the
    /// front and the rear wheelset's lateral displacement x_w = q1 +- h a q2, positive
    /// in flange contact on either side.
    fn switching_count(&self) -> usize {
        4
    }

    fn switching(&self, x: &[f64], _v: f64, s: &mut [f64]) {
        let b = self.params.b;
        let (w1, w2) = (x[0] + self.ha * x[1], x[0] - self.ha * x[1]);
        s[0] = w1 - b;
        s[1] = -w1 - b;
        s[2] = w2 - b;
        s[3] = -w2 - b;
    }

    fn eval_on(&self, piece: Piece, x: &[f64], v: f64, f: &mut [f64]) {
        self.evaluate(x, v, f, None, Some(Self::contact_of(piece)));
    }

    fn eval_with_derivatives_on(
        &self,
        piece: Piece,
        x: &[f64],
        v: f64,
        f: &mut [f64],
        jac: &mut DMatrix<f64>,
        fp: &mut [f64],
    ) {
        self.eval_with_derivatives_in(Some(Self::contact_of(piece)), x, v, f, jac, fp);
    }
}

impl Bogie {
    fn eval_with_derivatives_in(
        &self,
        contact: Option<[bool; 2]>,
        x: &[f64],
        v: f64,
        f: &mut [f64],
        jac: &mut DMatrix<f64>,
        fp: &mut [f64],
    ) {
        let mut g = [[0.0; 5]; 4];
        self.evaluate(x, v, f, Some(&mut g), contact);
        for r in 0..4 {
            for c in 0..4 {
                jac[(r, c)] = g[r][c];
            }
            fp[r] = g[r][4];
        }
    }
}
