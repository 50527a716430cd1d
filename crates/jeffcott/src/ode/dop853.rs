//! DOP853: explicit Runge-Kutta method of order 8 (Dormand and Prince), dense output of order 7.
//!
//! This is Hairer's `dop853.f` (Hairer, Norsett, Wanner, *Solving Ordinary Differential
//! Equations I*, 2nd ed., Springer 1993, sections II.5, II.6 and II.10; version of
//! October 11, 2009) written one step at a time behind the [`Stepper`] trait:
//!
//! * 12 stages per step, the last one evaluated at `t + h` on the new solution is the first
//!   stage of the next step (FSAL), so an accepted step costs 12 evaluations of `f`;
//! * the error estimate combines the embedded 5th-order (`err5`) and 3rd-order (`err3`)
//!   solutions, `err = |h| err5^2 / sqrt(n (err5^2 + 0.01 err3^2))`, with the component
//!   scale `sc_i = atol + rtol max(|y_i|, |y_new_i|)` and the RMS norm;
//! * the step-size controller is Hairer's (with Lund stabilisation, `beta = 0` by default):
//!   `safe = 0.9`, `0.333 <= h_new/h <= 6`, no growth right after a rejection;
//! * the starting step comes from Hairer's `hinit` heuristic when [`Options::h0`] is `None`;
//! * dense output of order 7 costs three more evaluations per accepted step (stages 14-16)
//!   and is computed right after each accepted step, unless the driver says through
//!   [`Stepper::set_dense_output`] that it will not interpolate; then only the cubic
//!   Hermite part of the interpolant is kept (free, order 3).
//!
//! Hairer's stiffness detection is left out.
//!
//! # Why written by hand
//!
//! Among the Rust crates, `differential-equations`' DOP853 locates events only coarsely
//! (the event state misses the section by up to 2e-7, which spoils finite-difference
//! derivatives of Poincare maps), `russell_ode` and `ode_solvers` have no events, and
//! `ode_solvers`' dense output returned 1e36 while reporting success. The rotor-stator
//! contact problem needs dense output together with precise location of several event
//! functions and a restart at switching surfaces; that is what [`super::integrate`] does on
//! top of this stepper.
//!
//! # Comparison with `differential-equations` 0.7 (measured by `tests/ode_dop853.rs`)
//!
//! Test `agrees_with_differential_equations_dop853`, rtol = atol = 1e-10, no output:
//!
//! | problem | crate | accepted | rejected | f evaluations | max difference |
//! | --- | --- | --- | --- | --- | --- |
//! | Kepler, e = 0.5, 10 periods | jeffcott | 348 | 133 | 5641 | 1.6e-12 |
//! | | differential-equations | 348 | 133 | 6686 | |
//! | Van der Pol, mu = 1, t = 20 | jeffcott | 184 | 56 | 2826 | 5.1e-14 |
//! | | differential-equations | 184 | 56 | 3379 | |
//!
//! Both follow Hairer's controller, so the step sequences coincide; the other crate also
//! spends the three dense-output stages on every step (`3 * accepted + 1` more evaluations)
//! where this one skips them when the driver needs no interpolation. Against a run at
//! 1e-14 both Van der Pol results are off by 9.4e-11.

use super::{OdeSystem, Options, SolverError, Stats, Stepper};

/// Coefficients of dop853.f (Dormand and Prince; dense output stages and `d` coefficients
/// from Hairer's code), as printed there.
#[allow(clippy::excessive_precision)]
mod coef {
    pub const C2: f64 = 0.526001519587677318785587544488e-01;
    pub const C3: f64 = 0.789002279381515978178381316732e-01;
    pub const C4: f64 = 0.118350341907227396726757197510e+00;
    pub const C5: f64 = 0.281649658092772603273242802490e+00;
    pub const C6: f64 = 0.333333333333333333333333333333e+00;
    pub const C7: f64 = 0.25e+00;
    pub const C8: f64 = 0.307692307692307692307692307692e+00;
    pub const C9: f64 = 0.651282051282051282051282051282e+00;
    pub const C10: f64 = 0.6e+00;
    pub const C11: f64 = 0.857142857142857142857142857142e+00;
    pub const C14: f64 = 0.1e+00;
    pub const C15: f64 = 0.2e+00;
    pub const C16: f64 = 0.777777777777777777777777777778e+00;

    pub const B1: f64 = 5.42937341165687622380535766363e-2;
    pub const B6: f64 = 4.45031289275240888144113950566e0;
    pub const B7: f64 = 1.89151789931450038304281599044e0;
    pub const B8: f64 = -5.8012039600105847814672114227e0;
    pub const B9: f64 = 3.1116436695781989440891606237e-1;
    pub const B10: f64 = -1.52160949662516078556178806805e-1;
    pub const B11: f64 = 2.01365400804030348374776537501e-1;
    pub const B12: f64 = 4.47106157277725905176885569043e-2;

    pub const BHH1: f64 = 0.244094488188976377952755905512e+00;
    pub const BHH2: f64 = 0.733846688281611857341361741547e+00;
    pub const BHH3: f64 = 0.220588235294117647058823529412e-01;

    pub const ER1: f64 = 0.1312004499419488073250102996e-01;
    pub const ER6: f64 = -0.1225156446376204440720569753e+01;
    pub const ER7: f64 = -0.4957589496572501915214079952e+00;
    pub const ER8: f64 = 0.1664377182454986536961530415e+01;
    pub const ER9: f64 = -0.3503288487499736816886487290e+00;
    pub const ER10: f64 = 0.3341791187130174790297318841e+00;
    pub const ER11: f64 = 0.8192320648511571246570742613e-01;
    pub const ER12: f64 = -0.2235530786388629525884427845e-01;

    pub const A21: f64 = 5.26001519587677318785587544488e-2;
    pub const A31: f64 = 1.97250569845378994544595329183e-2;
    pub const A32: f64 = 5.91751709536136983633785987549e-2;
    pub const A41: f64 = 2.95875854768068491816892993775e-2;
    pub const A43: f64 = 8.87627564304205475450678981324e-2;
    pub const A51: f64 = 2.41365134159266685502369798665e-1;
    pub const A53: f64 = -8.84549479328286085344864962717e-1;
    pub const A54: f64 = 9.24834003261792003115737966543e-1;
    pub const A61: f64 = 3.7037037037037037037037037037e-2;
    pub const A64: f64 = 1.70828608729473871279604482173e-1;
    pub const A65: f64 = 1.25467687566822425016691814123e-1;
    pub const A71: f64 = 3.7109375e-2;
    pub const A74: f64 = 1.70252211019544039314978060272e-1;
    pub const A75: f64 = 6.02165389804559606850219397283e-2;
    pub const A76: f64 = -1.7578125e-2;

    pub const A81: f64 = 3.70920001185047927108779319836e-2;
    pub const A84: f64 = 1.70383925712239993810214054705e-1;
    pub const A85: f64 = 1.07262030446373284651809199168e-1;
    pub const A86: f64 = -1.53194377486244017527936158236e-2;
    pub const A87: f64 = 8.27378916381402288758473766002e-3;
    pub const A91: f64 = 6.24110958716075717114429577812e-1;
    pub const A94: f64 = -3.36089262944694129406857109825e0;
    pub const A95: f64 = -8.68219346841726006818189891453e-1;
    pub const A96: f64 = 2.75920996994467083049415600797e1;
    pub const A97: f64 = 2.01540675504778934086186788979e1;
    pub const A98: f64 = -4.34898841810699588477366255144e1;
    pub const A101: f64 = 4.77662536438264365890433908527e-1;
    pub const A104: f64 = -2.48811461997166764192642586468e0;
    pub const A105: f64 = -5.90290826836842996371446475743e-1;
    pub const A106: f64 = 2.12300514481811942347288949897e1;
    pub const A107: f64 = 1.52792336328824235832596922938e1;
    pub const A108: f64 = -3.32882109689848629194453265587e1;
    pub const A109: f64 = -2.03312017085086261358222928593e-2;

    pub const A111: f64 = -9.3714243008598732571704021658e-1;
    pub const A114: f64 = 5.18637242884406370830023853209e0;
    pub const A115: f64 = 1.09143734899672957818500254654e0;
    pub const A116: f64 = -8.14978701074692612513997267357e0;
    pub const A117: f64 = -1.85200656599969598641566180701e1;
    pub const A118: f64 = 2.27394870993505042818970056734e1;
    pub const A119: f64 = 2.49360555267965238987089396762e0;
    pub const A1110: f64 = -3.0467644718982195003823669022e0;
    pub const A121: f64 = 2.27331014751653820792359768449e0;
    pub const A124: f64 = -1.05344954667372501984066689879e1;
    pub const A125: f64 = -2.00087205822486249909675718444e0;
    pub const A126: f64 = -1.79589318631187989172765950534e1;
    pub const A127: f64 = 2.79488845294199600508499808837e1;
    pub const A128: f64 = -2.85899827713502369474065508674e0;
    pub const A129: f64 = -8.87285693353062954433549289258e0;
    pub const A1210: f64 = 1.23605671757943030647266201528e1;
    pub const A1211: f64 = 6.43392746015763530355970484046e-1;

    pub const A141: f64 = 5.61675022830479523392909219681e-2;
    pub const A147: f64 = 2.53500210216624811088794765333e-1;
    pub const A148: f64 = -2.46239037470802489917441475441e-1;
    pub const A149: f64 = -1.24191423263816360469010140626e-1;
    pub const A1410: f64 = 1.5329179827876569731206322685e-1;
    pub const A1411: f64 = 8.20105229563468988491666602057e-3;
    pub const A1412: f64 = 7.56789766054569976138603589584e-3;
    pub const A1413: f64 = -8.298e-3;

    pub const A151: f64 = 3.18346481635021405060768473261e-2;
    pub const A156: f64 = 2.83009096723667755288322961402e-2;
    pub const A157: f64 = 5.35419883074385676223797384372e-2;
    pub const A158: f64 = -5.49237485713909884646569340306e-2;
    pub const A1511: f64 = -1.08347328697249322858509316994e-4;
    pub const A1512: f64 = 3.82571090835658412954920192323e-4;
    pub const A1513: f64 = -3.40465008687404560802977114492e-4;
    pub const A1514: f64 = 1.41312443674632500278074618366e-1;
    pub const A161: f64 = -4.28896301583791923408573538692e-1;
    pub const A166: f64 = -4.69762141536116384314449447206e0;
    pub const A167: f64 = 7.68342119606259904184240953878e0;
    pub const A168: f64 = 4.06898981839711007970213554331e0;
    pub const A169: f64 = 3.56727187455281109270669543021e-1;
    pub const A1613: f64 = -1.39902416515901462129418009734e-3;
    pub const A1614: f64 = 2.9475147891527723389556272149e0;
    pub const A1615: f64 = -9.15095847217987001081870187138e0;

    pub const D41: f64 = -0.84289382761090128651353491142e+01;
    pub const D46: f64 = 0.56671495351937776962531783590e+00;
    pub const D47: f64 = -0.30689499459498916912797304727e+01;
    pub const D48: f64 = 0.23846676565120698287728149680e+01;
    pub const D49: f64 = 0.21170345824450282767155149946e+01;
    pub const D410: f64 = -0.87139158377797299206789907490e+00;
    pub const D411: f64 = 0.22404374302607882758541771650e+01;
    pub const D412: f64 = 0.63157877876946881815570249290e+00;
    pub const D413: f64 = -0.88990336451333310820698117400e-01;
    pub const D414: f64 = 0.18148505520854727256656404962e+02;
    pub const D415: f64 = -0.91946323924783554000451984436e+01;
    pub const D416: f64 = -0.44360363875948939664310572000e+01;

    pub const D51: f64 = 0.10427508642579134603413151009e+02;
    pub const D56: f64 = 0.24228349177525818288430175319e+03;
    pub const D57: f64 = 0.16520045171727028198505394887e+03;
    pub const D58: f64 = -0.37454675472269020279518312152e+03;
    pub const D59: f64 = -0.22113666853125306036270938578e+02;
    pub const D510: f64 = 0.77334326684722638389603898808e+01;
    pub const D511: f64 = -0.30674084731089398182061213626e+02;
    pub const D512: f64 = -0.93321305264302278729567221706e+01;
    pub const D513: f64 = 0.15697238121770843886131091075e+02;
    pub const D514: f64 = -0.31139403219565177677282850411e+02;
    pub const D515: f64 = -0.93529243588444783865713862664e+01;
    pub const D516: f64 = 0.35816841486394083752465898540e+02;

    pub const D61: f64 = 0.19985053242002433820987653617e+02;
    pub const D66: f64 = -0.38703730874935176555105901742e+03;
    pub const D67: f64 = -0.18917813819516756882830838328e+03;
    pub const D68: f64 = 0.52780815920542364900561016686e+03;
    pub const D69: f64 = -0.11573902539959630126141871134e+02;
    pub const D610: f64 = 0.68812326946963000169666922661e+01;
    pub const D611: f64 = -0.10006050966910838403183860980e+01;
    pub const D612: f64 = 0.77771377980534432092869265740e+00;
    pub const D613: f64 = -0.27782057523535084065932004339e+01;
    pub const D614: f64 = -0.60196695231264120758267380846e+02;
    pub const D615: f64 = 0.84320405506677161018159903784e+02;
    pub const D616: f64 = 0.11992291136182789328035130030e+02;

    pub const D71: f64 = -0.25693933462703749003312586129e+02;
    pub const D76: f64 = -0.15418974869023643374053993627e+03;
    pub const D77: f64 = -0.23152937917604549567536039109e+03;
    pub const D78: f64 = 0.35763911791061412378285349910e+03;
    pub const D79: f64 = 0.93405324183624310003907691704e+02;
    pub const D710: f64 = -0.37458323136451633156875139351e+02;
    pub const D711: f64 = 0.10409964950896230045147246184e+03;
    pub const D712: f64 = 0.29840293426660503123344363579e+02;
    pub const D713: f64 = -0.43533456590011143754432175058e+02;
    pub const D714: f64 = 0.96324553959188282948394950600e+02;
    pub const D715: f64 = -0.39177261675615439165231486172e+02;
    pub const D716: f64 = -0.14972683625798562581422125276e+03;
}

use coef::*;

/// Number of stage vectors kept: stages 1..=16 (stage 13 is `f(t + h, y_new)`).
const NSTAGES: usize = 16;

/// One stage: its node `c` and the nonzero entries `(j, a_ij)` of its row of the Butcher
/// matrix, `j` counting stages from 0.
type Row = (f64, &'static [(usize, f64)]);

/// Stages 2..=12 of the step (index 1..=11; stage 12 is evaluated at `t + h`).
const STEP_STAGES: [Row; 11] = [
    (C2, &[(0, A21)]),
    (C3, &[(0, A31), (1, A32)]),
    (C4, &[(0, A41), (2, A43)]),
    (C5, &[(0, A51), (2, A53), (3, A54)]),
    (C6, &[(0, A61), (3, A64), (4, A65)]),
    (C7, &[(0, A71), (3, A74), (4, A75), (5, A76)]),
    (C8, &[(0, A81), (3, A84), (4, A85), (5, A86), (6, A87)]),
    (
        C9,
        &[(0, A91), (3, A94), (4, A95), (5, A96), (6, A97), (7, A98)],
    ),
    (
        C10,
        &[
            (0, A101),
            (3, A104),
            (4, A105),
            (5, A106),
            (6, A107),
            (7, A108),
            (8, A109),
        ],
    ),
    (
        C11,
        &[
            (0, A111),
            (3, A114),
            (4, A115),
            (5, A116),
            (6, A117),
            (7, A118),
            (8, A119),
            (9, A1110),
        ],
    ),
    (
        1.0,
        &[
            (0, A121),
            (3, A124),
            (4, A125),
            (5, A126),
            (6, A127),
            (7, A128),
            (8, A129),
            (9, A1210),
            (10, A1211),
        ],
    ),
];

/// The extra stages 14..=16 of the dense output (index 13..=15; index 12 is `f(t+h, y_new)`).
const DENSE_STAGES: [Row; 3] = [
    (
        C14,
        &[
            (0, A141),
            (6, A147),
            (7, A148),
            (8, A149),
            (9, A1410),
            (10, A1411),
            (11, A1412),
            (12, A1413),
        ],
    ),
    (
        C15,
        &[
            (0, A151),
            (5, A156),
            (6, A157),
            (7, A158),
            (10, A1511),
            (11, A1512),
            (12, A1513),
            (13, A1514),
        ],
    ),
    (
        C16,
        &[
            (0, A161),
            (5, A166),
            (6, A167),
            (7, A168),
            (8, A169),
            (12, A1613),
            (13, A1614),
            (14, A1615),
        ],
    ),
];

/// Weights of the 8th-order solution.
const B: [(usize, f64); 8] = [
    (0, B1),
    (5, B6),
    (6, B7),
    (7, B8),
    (8, B9),
    (9, B10),
    (10, B11),
    (11, B12),
];

/// Weights of the 5th-order error estimate `err5`.
const ER: [(usize, f64); 8] = [
    (0, ER1),
    (5, ER6),
    (6, ER7),
    (7, ER8),
    (8, ER9),
    (9, ER10),
    (10, ER11),
    (11, ER12),
];

/// The four high-order coefficient rows of the dense output, over stages 1, 6..=16.
const D: [[(usize, f64); 12]; 4] = [
    [
        (0, D41),
        (5, D46),
        (6, D47),
        (7, D48),
        (8, D49),
        (9, D410),
        (10, D411),
        (11, D412),
        (12, D413),
        (13, D414),
        (14, D415),
        (15, D416),
    ],
    [
        (0, D51),
        (5, D56),
        (6, D57),
        (7, D58),
        (8, D59),
        (9, D510),
        (10, D511),
        (11, D512),
        (12, D513),
        (13, D514),
        (14, D515),
        (15, D516),
    ],
    [
        (0, D61),
        (5, D66),
        (6, D67),
        (7, D68),
        (8, D69),
        (9, D610),
        (10, D611),
        (11, D612),
        (12, D613),
        (13, D614),
        (14, D615),
        (15, D616),
    ],
    [
        (0, D71),
        (5, D76),
        (6, D77),
        (7, D78),
        (8, D79),
        (9, D710),
        (10, D711),
        (11, D712),
        (12, D713),
        (13, D714),
        (14, D715),
        (15, D716),
    ],
];

/// The DOP853 stepper.
///
/// Controller parameters are Hairer's defaults and can be changed with the builder methods
/// [`Dop853::with_controller`]; everything else comes from [`Options`].
#[derive(Clone, Debug)]
pub struct Dop853 {
    t: f64,
    t_prev: f64,
    y: Vec<f64>,
    stats: Stats,

    // Options, fixed at `init`.
    n: usize,
    rtol: f64,
    atol: f64,
    h_max: f64,
    max_steps: u64,
    t_end: f64,

    // Controller.
    safe: f64,
    fac1: f64,
    fac2: f64,
    beta: f64,
    facold: f64,
    /// Step to try next.
    h: f64,
    /// The last trial was rejected.
    reject: bool,

    // Work space.
    /// Stage derivatives, stage `j` at `k[j*n..(j+1)*n]`; stage 0 is `f(t, y)` (FSAL).
    k: Vec<f64>,
    /// Stage argument.
    y1: Vec<f64>,
    /// Candidate new solution.
    y_new: Vec<f64>,

    // Dense output of the last accepted step.
    dense: bool,
    /// `cont[j*n + i]`, j = 0..8, as `CONT` in dop853.f.
    cont: Vec<f64>,
    /// Step size of the last accepted step (the denominator of `s`).
    h_dense: f64,

    initialized: bool,
}

impl Default for Dop853 {
    fn default() -> Self {
        Dop853 {
            t: 0.0,
            t_prev: 0.0,
            y: Vec::new(),
            stats: Stats::default(),
            n: 0,
            rtol: 0.0,
            atol: 0.0,
            h_max: f64::INFINITY,
            max_steps: 0,
            t_end: 0.0,
            safe: 0.9,
            fac1: 0.333,
            fac2: 6.0,
            beta: 0.0,
            facold: 1e-4,
            h: 0.0,
            reject: false,
            k: Vec::new(),
            y1: Vec::new(),
            y_new: Vec::new(),
            dense: true,
            cont: Vec::new(),
            h_dense: 0.0,
            initialized: false,
        }
    }
}

// The three sums over stages of a step (its stage arguments, the solution with its error
// estimate, the dense output's rows), each twice: for any dimension `n`, component by
// component, and for a dimension `N` known at compile time (the models' 3 to 6, the
// rigid model's variational systems of 12 and 20), its `N` sums side by side in registers
// without index checks (10 to 20 % less CPU on the torsion maps, measured: README,
// "End-to-end benchmark"; with one slice per stage instead, for any `n`, 12 % more at
// `n = 4`). Every component's sum
// runs over the stages in the same order, `s += a k` from `s = 0`, so the two give the
// same bits (tested).

/// Run `$fixed` with the dimension `$n` as the const parameter where a kernel exists
/// (`fn_name::<N>(args)`), `$any` otherwise.
macro_rules! fixed_dim {
    ($n:expr, $f:ident($($arg:expr),*), $any:expr) => {
        match $n {
            3 => $f::<3>($($arg),*),
            4 => $f::<4>($($arg),*),
            5 => $f::<5>($($arg),*),
            6 => $f::<6>($($arg),*),
            12 => $f::<12>($($arg),*),
            20 => $f::<20>($($arg),*),
            _ => $any,
        }
    };
}

/// `y1 = y + h sum_j a_j k_j` over `row`, dimension `n`.
fn stage_argument_any(
    n: usize,
    y: &[f64],
    k: &[f64],
    y1: &mut [f64],
    h: f64,
    row: &[(usize, f64)],
) {
    for i in 0..n {
        let mut s = 0.0;
        for &(j, a) in row {
            s += a * k[j * n + i];
        }
        y1[i] = y[i] + h * s;
    }
}

/// [`stage_argument_any`] for dimension `N`.
#[inline]
fn stage_argument_fixed<const N: usize>(
    y: &[f64],
    k: &[f64],
    y1: &mut [f64],
    h: f64,
    row: &[(usize, f64)],
) {
    let s = row_sum_fixed::<N>(k.as_chunks::<N>().0, row);
    for i in 0..N {
        y1[i] = y[i] + h * s[i];
    }
}

/// `sum_j a_j k_j` over `row`, each component from 0 in the row's order (the shared
/// inner loop of [`stage_argument_fixed`] and [`dense_rows_fixed`]).
#[inline]
fn row_sum_fixed<const N: usize>(k: &[[f64; N]], row: &[(usize, f64)]) -> [f64; N] {
    let mut s = [0.0; N];
    for &(j, a) in row {
        let kj = &k[j];
        for i in 0..N {
            s[i] += a * kj[i];
        }
    }
    s
}

/// `bs = sum_j b_j k_j` and `es = sum_j e_j k_j` (`B`, `ER`: the solution's increment and
/// the fifth-order error estimate), dimension `n`.
fn weighted_sums_any(n: usize, k: &[f64], bs: &mut [f64], es: &mut [f64]) {
    for i in 0..n {
        let mut bsum = 0.0;
        let mut e5 = 0.0;
        for (&(j, b), &(_, e)) in B.iter().zip(ER.iter()) {
            let kj = k[j * n + i];
            bsum += b * kj;
            e5 += e * kj;
        }
        bs[i] = bsum;
        es[i] = e5;
    }
}

/// [`weighted_sums_any`] for dimension `N`.
#[inline]
fn weighted_sums_fixed<const N: usize>(k: &[f64], bs: &mut [f64], es: &mut [f64]) {
    let (k, _) = k.as_chunks::<N>();
    let (mut b_acc, mut e_acc) = ([0.0; N], [0.0; N]);
    for (&(j, b), &(_, e)) in B.iter().zip(ER.iter()) {
        let kj = &k[j];
        for i in 0..N {
            b_acc[i] += b * kj[i];
            e_acc[i] += e * kj[i];
        }
    }
    bs[..N].copy_from_slice(&b_acc);
    es[..N].copy_from_slice(&e_acc);
}

/// Rows 4..8 of the dense output, `cont[4 + r] = h sum_j d_rj k_j`, dimension `n`.
fn dense_rows_any(n: usize, k: &[f64], cont: &mut [f64], h: f64) {
    for (r, drow) in D.iter().enumerate() {
        for i in 0..n {
            let mut s = 0.0;
            for &(j, d) in drow {
                s += d * k[j * n + i];
            }
            cont[(4 + r) * n + i] = h * s;
        }
    }
}

/// [`dense_rows_any`] for dimension `N`.
#[inline]
fn dense_rows_fixed<const N: usize>(k: &[f64], cont: &mut [f64], h: f64) {
    let (k, _) = k.as_chunks::<N>();
    let (cont, _) = cont.as_chunks_mut::<N>();
    for (r, drow) in D.iter().enumerate() {
        let s = row_sum_fixed::<N>(k, drow);
        for i in 0..N {
            cont[4 + r][i] = h * s[i];
        }
    }
}

impl Dop853 {
    /// A new stepper with Hairer's controller defaults (`safe = 0.9`, `fac1 = 0.333`,
    /// `fac2 = 6`, `beta = 0`).
    pub fn new() -> Self {
        Self::default()
    }

    /// The same stepper with other step-size controller parameters (dop853.f's `WORK(2..5)`):
    /// safety factor `safe` in (1e-4, 1), step ratio bounds `fac1 <= h_new/h <= fac2` with
    /// `0 < fac1 <= 1 <= fac2`, and Lund stabilisation `beta` in [0, 0.2]. Checked in `init`.
    pub fn with_controller(mut self, safe: f64, fac1: f64, fac2: f64, beta: f64) -> Self {
        self.safe = safe;
        self.fac1 = fac1;
        self.fac2 = fac2;
        self.beta = beta;
        self
    }

    /// Step size the controller proposes for the next step.
    pub fn next_step_size(&self) -> f64 {
        self.h
    }

    /// Set the dense output of the last step to the constant `y` on `[t, t]`.
    fn constant_dense(&mut self) {
        let n = self.n;
        self.cont.iter_mut().for_each(|c| *c = 0.0);
        self.cont[..n].copy_from_slice(&self.y);
        self.h_dense = 0.0;
    }

    /// Evaluate `f(t, y)` into stage 0 and check it.
    fn eval_fsal<S: OdeSystem>(&mut self, sys: &S) -> Result<(), SolverError> {
        let n = self.n;
        sys.rhs(self.t, &self.y, &mut self.k[..n]);
        self.stats.rhs_evals += 1;
        if self.k[..n].iter().any(|v| !v.is_finite()) {
            return Err(SolverError::NonFinite { t: self.t });
        }
        Ok(())
    }

    /// Hairer's `hinit`: a starting step from `f0 = k[0]`, one more evaluation of `f`.
    fn hinit<S: OdeSystem>(&mut self, sys: &S, h_max: f64) -> f64 {
        let n = self.n;
        let (f0, rest) = self.k.split_at_mut(n);
        let f1 = &mut rest[..n];
        // Components with a zero scale (atol = 0 and y_i = 0) carry no information here.
        let (atol, rtol) = (self.atol, self.rtol);
        let scale = |yi: f64| atol + rtol * yi.abs();
        let mut dnf = 0.0;
        let mut dny = 0.0;
        for (&yi, &fi) in self.y.iter().zip(f0.iter()) {
            let sk = scale(yi);
            if sk > 0.0 {
                dnf += (fi / sk).powi(2);
                dny += (yi / sk).powi(2);
            }
        }
        let mut h = if dnf <= 1e-10 || dny <= 1e-10 {
            1.0e-6
        } else {
            (dny / dnf).sqrt() * 0.01
        };
        h = h.min(h_max);
        for ((y1, &yi), &fi) in self.y1.iter_mut().zip(&self.y).zip(f0.iter()) {
            *y1 = yi + h * fi;
        }
        sys.rhs(self.t + h, &self.y1, f1);
        self.stats.rhs_evals += 1;
        let mut der2 = 0.0;
        for ((&yi, &a), &b) in self.y.iter().zip(f0.iter()).zip(f1.iter()) {
            let sk = scale(yi);
            if sk > 0.0 {
                der2 += ((b - a) / sk).powi(2);
            }
        }
        der2 = der2.sqrt() / h;
        let der12 = der2.abs().max(dnf.sqrt());
        let h1 = if der12 <= 1e-15 || !der12.is_finite() {
            // A non-finite `der2` means `f` misbehaves near `t + h`; start small, the error
            // control or the finiteness checks of `step` take it from there.
            if der12.is_finite() {
                1.0e-6_f64.max(h.abs() * 1.0e-3)
            } else {
                h * 1.0e-3
            }
        } else {
            (0.01 / der12).powf(1.0 / 8.0)
        };
        // Floored at 1e3 ulps of t (as Rodas5P and Radau5): at a large t the heuristic can
        // return a step that t does not resolve.
        (100.0 * h.abs())
            .min(h1)
            .max(1e3 * f64::EPSILON * self.t.abs())
            .min(h_max)
    }

    /// `y1 = y + h * sum_j a_j k_j` for one stage row.
    fn stage_argument(&mut self, h: f64, row: &[(usize, f64)]) {
        let (y, k, y1) = (&self.y, &self.k, &mut self.y1[..]);
        fixed_dim!(self.n, stage_argument_fixed(y, k, y1, h, row), {
            stage_argument_any(self.n, y, k, y1, h, row)
        });
    }

    /// Evaluate stage `idx` at `t + c h` on `y1`.
    fn eval_stage<S: OdeSystem>(&mut self, sys: &S, idx: usize, t: f64) {
        let n = self.n;
        sys.rhs(t, &self.y1, &mut self.k[idx * n..(idx + 1) * n]);
        self.stats.rhs_evals += 1;
    }

    /// Time of the first stage of the current trial step with a non-finite derivative.
    fn first_nonfinite_stage(&self, h: f64) -> f64 {
        let n = self.n;
        let nodes: Vec<f64> = std::iter::once(0.0)
            .chain(STEP_STAGES.iter().map(|r| r.0))
            .collect();
        for (j, c) in nodes.iter().enumerate() {
            if self.k[j * n..(j + 1) * n].iter().any(|v| !v.is_finite()) {
                return self.t + c * h;
            }
        }
        self.t
    }

    /// Compute the dense output coefficients of the step just accepted (before `y`, `t`
    /// are moved on), with stage 12 (index 12) already holding `f(t + h, y_new)`.
    fn prepare_dense<S: OdeSystem>(&mut self, sys: &S, h: f64) {
        let n = self.n;
        for i in 0..n {
            let ydiff = self.y_new[i] - self.y[i];
            let bspl = h * self.k[i] - ydiff;
            self.cont[i] = self.y[i];
            self.cont[n + i] = ydiff;
            self.cont[2 * n + i] = bspl;
            self.cont[3 * n + i] = ydiff - h * self.k[12 * n + i] - bspl;
        }
        if !self.dense {
            for c in &mut self.cont[4 * n..] {
                *c = 0.0;
            }
            return;
        }
        for (m, &(c, row)) in DENSE_STAGES.iter().enumerate() {
            self.stage_argument(h, row);
            self.eval_stage(sys, 13 + m, self.t + c * h);
        }
        let (k, cont) = (&self.k, &mut self.cont[..]);
        fixed_dim!(
            n,
            dense_rows_fixed(k, cont, h),
            dense_rows_any(n, k, cont, h)
        );
    }
}

impl Stepper for Dop853 {
    fn init<S: OdeSystem>(
        &mut self,
        sys: &S,
        t0: f64,
        y0: &[f64],
        t_end: f64,
        opts: &Options,
    ) -> Result<(), SolverError> {
        let bad = |s: String| Err(SolverError::InvalidInput(s));
        let n = sys.dim();
        if y0.len() != n {
            return bad(format!(
                "initial state has {} components, the system has {n}",
                y0.len()
            ));
        }
        if !(opts.rtol > 0.0 && opts.rtol.is_finite()) {
            return bad(format!(
                "rtol must be positive and finite, got {}",
                opts.rtol
            ));
        }
        if !(opts.atol >= 0.0 && opts.atol.is_finite()) {
            return bad(format!(
                "atol must be non-negative and finite, got {}",
                opts.atol
            ));
        }
        if opts.h_max.is_nan() || opts.h_max <= 0.0 {
            return bad(format!("h_max must be positive, got {}", opts.h_max));
        }
        if let Some(h0) = opts.h0 {
            if !(h0 > 0.0 && h0.is_finite()) {
                return bad(format!("h0 must be positive and finite, got {h0}"));
            }
        }
        if opts.max_steps == 0 {
            return bad("max_steps must be at least 1".into());
        }
        if !t0.is_finite() || !t_end.is_finite() || t_end <= t0 {
            return bad(format!(
                "the span must be finite with t_end > t0, got [{t0}, {t_end}]"
            ));
        }
        if let Some(i) = y0.iter().position(|v| !v.is_finite()) {
            return bad(format!("initial state component {i} is {}", y0[i]));
        }
        let controller_ok = self.safe > 1e-4
            && self.safe < 1.0
            && self.fac1 > 0.0
            && self.fac1 <= 1.0
            && self.fac2 >= 1.0
            && self.fac2.is_finite()
            && (0.0..=0.2).contains(&self.beta);
        if !controller_ok {
            return bad(format!(
                "controller parameters out of range: safe = {}, fac1 = {}, fac2 = {}, beta = {}",
                self.safe, self.fac1, self.fac2, self.beta
            ));
        }

        self.n = n;
        self.rtol = opts.rtol;
        self.atol = opts.atol;
        // dop853.f: HMAX defaults to XEND - X.
        self.h_max = opts.h_max.min(t_end - t0);
        self.max_steps = opts.max_steps;
        self.t_end = t_end;
        self.t = t0;
        self.t_prev = t0;
        self.y = y0.to_vec();
        self.stats = Stats::default();
        self.k = vec![0.0; NSTAGES * n];
        self.y1 = vec![0.0; n];
        self.y_new = vec![0.0; n];
        self.cont = vec![0.0; 8 * n];
        self.facold = 1e-4;
        self.reject = false;
        self.initialized = true;
        self.constant_dense();
        self.eval_fsal(sys)?;
        self.h = match opts.h0 {
            Some(h0) => h0.min(self.h_max),
            None => self.hinit(sys, self.h_max),
        };
        Ok(())
    }

    fn step<S: OdeSystem>(&mut self, sys: &S, t_stop: f64) -> Result<(), SolverError> {
        if !self.initialized {
            return Err(SolverError::InvalidInput(
                "Dop853::step called before init".into(),
            ));
        }
        if t_stop.is_nan() || t_stop <= self.t {
            return Err(SolverError::InvalidInput(format!(
                "step towards t_stop = {t_stop} from t = {}: t_stop must lie ahead",
                self.t
            )));
        }
        let n = self.n;
        let expo1 = 1.0 / 8.0 - self.beta * 0.2;
        let facc1 = 1.0 / self.fac1;
        let facc2 = 1.0 / self.fac2;
        loop {
            if self.stats.steps + self.stats.rejected >= self.max_steps {
                return Err(SolverError::MaxSteps {
                    t: self.t,
                    max_steps: self.max_steps,
                });
            }
            let mut h = self.h;
            // Underflow: the proposed step is below what t can resolve (and is not merely
            // the small remainder up to t_stop).
            if h.is_nan()
                || h <= 0.0
                || (h < 16.0 * f64::EPSILON * self.t.abs() && t_stop - self.t > h)
            {
                return Err(SolverError::StepSizeUnderflow { t: self.t, h });
            }
            let mut last = false;
            if self.t + 1.01 * h - t_stop > 0.0 {
                let rem = t_stop - self.t;
                if rem <= self.h_max * (1.0 + 1e-12) {
                    h = rem;
                    last = true;
                } else {
                    // Stretching to t_stop would exceed h_max: two equal steps instead.
                    h = 0.5 * rem;
                }
            }

            // The twelve stages (stage 0 is FSAL).
            for (m, &(c, row)) in STEP_STAGES.iter().enumerate() {
                self.stage_argument(h, row);
                let tc = if m == STEP_STAGES.len() - 1 {
                    self.t + h
                } else {
                    self.t + c * h
                };
                self.eval_stage(sys, m + 1, tc);
            }

            // Solution and error estimate.
            let mut err = 0.0;
            let mut err2 = 0.0;
            let mut finite = true;
            {
                let k = &self.k;
                // The sums into `y1` and `y_new` (free until the stage arguments of the next
                // trial; `y_new` is overwritten component by component below).
                let (bs, es) = (&mut self.y1[..], &mut self.y_new[..]);
                fixed_dim!(
                    n,
                    weighted_sums_fixed(k, bs, es),
                    weighted_sums_any(n, k, bs, es)
                );
                for i in 0..n {
                    let (bsum, e5) = (self.y1[i], self.y_new[i]);
                    let ynew = self.y[i] + h * bsum;
                    self.y_new[i] = ynew;
                    let e3 = bsum - BHH1 * k[i] - BHH2 * k[8 * n + i] - BHH3 * k[11 * n + i];
                    if !(e5.is_finite() && e3.is_finite() && ynew.is_finite()) {
                        finite = false;
                    }
                    let sk = (self.atol + self.rtol * self.y[i].abs().max(ynew.abs()))
                        .max(f64::MIN_POSITIVE);
                    err2 += (e3 / sk).powi(2);
                    err += (e5 / sk).powi(2);
                }
            }
            if !finite {
                return Err(SolverError::NonFinite {
                    t: self.first_nonfinite_stage(h),
                });
            }
            let mut deno = err + 0.01 * err2;
            if deno <= 0.0 {
                deno = 1.0;
            }
            err = h * err * (1.0 / (n as f64 * deno)).sqrt();
            if err.is_nan() {
                // inf / inf from overflowing scaled errors: the step is far too large.
                err = f64::INFINITY;
            }

            // New step size.
            let fac11 = err.powf(expo1);
            // `facold^0 = 1` exactly (whatever `facold`), so without Lund stabilisation the
            // power, one `pow` per trial step, is skipped: the same bits.
            let fac = if self.beta == 0.0 {
                fac11
            } else {
                fac11 / self.facold.powf(self.beta)
            };
            let fac = facc2.max(facc1.min(fac / self.safe));
            let mut hnew = h / fac;

            if err <= 1.0 {
                // Accepted.
                self.facold = err.max(1.0e-4);
                self.stats.steps += 1;
                let t_new = if last { t_stop } else { self.t + h };
                sys.rhs(t_new, &self.y_new, &mut self.k[12 * n..13 * n]);
                self.stats.rhs_evals += 1;
                if self.k[12 * n..13 * n].iter().any(|v| !v.is_finite()) {
                    return Err(SolverError::NonFinite { t: t_new });
                }
                self.prepare_dense(sys, h);
                self.h_dense = h;
                self.k.copy_within(12 * n..13 * n, 0);
                std::mem::swap(&mut self.y, &mut self.y_new);
                self.t_prev = self.t;
                self.t = t_new;
                hnew = hnew.min(self.h_max);
                if self.reject {
                    hnew = hnew.min(h);
                }
                self.reject = false;
                self.h = hnew;
                return Ok(());
            }
            // Rejected.
            self.h = h / facc1.min(fac11 / self.safe);
            self.reject = true;
            self.stats.rejected += 1;
        }
    }

    fn restart<S: OdeSystem>(&mut self, sys: &S, t: f64, y: &[f64]) -> Result<(), SolverError> {
        if !self.initialized {
            return Err(SolverError::InvalidInput(
                "Dop853::restart called before init".into(),
            ));
        }
        if y.len() != self.n {
            return Err(SolverError::InvalidInput(format!(
                "restart state has {} components, the system has {}",
                y.len(),
                self.n
            )));
        }
        if !t.is_finite() || y.iter().any(|v| !v.is_finite()) {
            return Err(SolverError::NonFinite { t });
        }
        self.t = t;
        self.t_prev = t;
        self.y.copy_from_slice(y);
        self.constant_dense();
        self.facold = 1e-4;
        self.reject = false;
        self.eval_fsal(sys)?;
        let remaining = self.t_end - t;
        let h_max = if remaining > 0.0 {
            self.h_max.min(remaining)
        } else {
            self.h_max
        };
        self.h = self.hinit(sys, h_max);
        Ok(())
    }

    fn t(&self) -> f64 {
        self.t
    }

    fn t_prev(&self) -> f64 {
        self.t_prev
    }

    fn y(&self) -> &[f64] {
        &self.y
    }

    /// Dense output on the last accepted step: order 7 (Hairer's `CONTD8`), or cubic Hermite
    /// if dense output was switched off. Outside `[t_prev, t]` the polynomial is
    /// extrapolated.
    fn interpolate(&self, t: f64, out: &mut [f64]) {
        let n = self.n;
        let c = &self.cont;
        if self.h_dense == 0.0 {
            out[..n].copy_from_slice(&c[..n]);
            return;
        }
        let s = (t - self.t_prev) / self.h_dense;
        let s1 = 1.0 - s;
        for i in 0..n {
            let conpar = c[4 * n + i] + s * (c[5 * n + i] + s1 * (c[6 * n + i] + s * c[7 * n + i]));
            out[i] = c[i] + s * (c[n + i] + s1 * (c[2 * n + i] + s * (c[3 * n + i] + s1 * conpar)));
        }
    }

    fn stats(&self) -> Stats {
        self.stats
    }

    fn set_dense_output(&mut self, needed: bool) {
        self.dense = needed;
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn row_sum(row: &[(usize, f64)]) -> f64 {
        row.iter().map(|r| r.1).sum()
    }

    #[test]
    fn rows_sum_to_nodes() {
        for &(c, row) in STEP_STAGES.iter().chain(DENSE_STAGES.iter()) {
            assert!((row_sum(row) - c).abs() < 1e-14, "c = {c}");
        }
        assert!((row_sum(&B) - 1.0).abs() < 1e-14);
        assert!(row_sum(&ER).abs() < 1e-14);
        assert!((BHH1 + BHH2 + BHH3 - 1.0).abs() < 1e-14);
    }

    /// The fixed-dimension kernels give the generic ones' bits, for every dimension
    /// `fixed_dim!` dispatches, on stages of mixed signs and magnitudes.
    #[test]
    fn fixed_kernels_give_the_generic_bits() {
        let mut state = 0x9e37_79b9_7f4a_7c15u64;
        let mut next = || {
            state ^= state << 13;
            state ^= state >> 7;
            state ^= state << 17;
            let u = (state >> 11) as f64 / (1u64 << 53) as f64;
            (u - 0.5) * 10f64.powi((state % 9) as i32 - 4)
        };
        for n in [3usize, 4, 5, 6, 12, 20] {
            for _ in 0..50 {
                let k: Vec<f64> = (0..NSTAGES * n).map(|_| next()).collect();
                let y: Vec<f64> = (0..n).map(|_| next()).collect();
                let h = next().abs() + 1e-3;
                for &(_, row) in STEP_STAGES.iter().chain(DENSE_STAGES.iter()) {
                    let (mut a, mut b) = (vec![0.0; n], vec![0.0; n]);
                    stage_argument_any(n, &y, &k, &mut a, h, row);
                    fixed_dim!(
                        n,
                        stage_argument_fixed(&y, &k, &mut b, h, row),
                        unreachable!()
                    );
                    assert!(
                        a.iter().zip(&b).all(|(p, q)| p.to_bits() == q.to_bits()),
                        "n = {n}"
                    );
                }
                let (mut b1, mut e1, mut b2, mut e2) =
                    (vec![0.0; n], vec![0.0; n], vec![0.0; n], vec![0.0; n]);
                weighted_sums_any(n, &k, &mut b1, &mut e1);
                fixed_dim!(n, weighted_sums_fixed(&k, &mut b2, &mut e2), unreachable!());
                assert_eq!(
                    b1.iter().map(|v| v.to_bits()).collect::<Vec<_>>(),
                    b2.iter().map(|v| v.to_bits()).collect::<Vec<_>>()
                );
                assert_eq!(
                    e1.iter().map(|v| v.to_bits()).collect::<Vec<_>>(),
                    e2.iter().map(|v| v.to_bits()).collect::<Vec<_>>()
                );
                let (mut c1, mut c2) = (vec![0.0; 8 * n], vec![0.0; 8 * n]);
                dense_rows_any(n, &k, &mut c1, h);
                fixed_dim!(n, dense_rows_fixed(&k, &mut c2, h), unreachable!());
                assert_eq!(
                    c1.iter().map(|v| v.to_bits()).collect::<Vec<_>>(),
                    c2.iter().map(|v| v.to_bits()).collect::<Vec<_>>()
                );
            }
        }
    }

    /// The weights integrate polynomials up to degree 7 exactly (quadrature conditions of
    /// order 8: sum b_i c_i^(q-1) = 1/q).
    #[test]
    fn quadrature_conditions() {
        let mut c = [0.0; 12];
        for (m, r) in STEP_STAGES.iter().enumerate() {
            c[m + 1] = r.0;
        }
        for q in 1..=8 {
            let s: f64 = B.iter().map(|&(j, b)| b * c[j].powi(q - 1)).sum();
            assert!((s - 1.0 / q as f64).abs() < 1e-13, "q = {q}: {s}");
        }
    }
}
