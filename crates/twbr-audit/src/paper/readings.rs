//! Every reading of a misprint the transcription makes, with the reason.
//! The report lists them all; none of them corrects the paper.

/// One reading of a misprint.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub struct Reading {
    /// Where, e.g. `(27) m13`.
    pub at: &'static str,
    /// What is printed.
    pub printed: &'static str,
    /// How the transcription reads it.
    pub read_as: &'static str,
    /// Why.
    pub why: &'static str,
}

/// All readings, in the order of the paper.
pub const READINGS: &[Reading] = &[
    Reading {
        at: "Table 1 / (15)",
        printed: "damping constant 'd' in N s²/rad²; (15) and (29) use 'c'",
        read_as: "one waist damping c (model parameter `c`) in N·m·s/rad",
        why: "(15) D = c/2 (θ̇b2 − θ̇b1)² makes c a viscous torque coefficient; Table 1's unit would make D a force, not a power (checked as `table1-units`)",
    },
    Reading {
        at: "Table 1",
        printed: "bending stiffness k in N/rad",
        read_as: "k in N·m/rad (model parameter `k`)",
        why: "U^E = k/2 (θb2 − θb1)² (11) must be an energy; with N/rad it would be in N (checked as `table1-units`)",
    },
    Reading {
        at: "(1)",
        printed: "r0 = [x y z]ᵀ",
        read_as: "z = 0",
        why: "(4)–(5) put the wheel centres at height 0 and (10) has no z term; a constant z changes nothing",
    },
    Reading {
        at: "(4)",
        printed: "r_wi = [x − ½L_bi sα, y + ½L_bi cα, 0]",
        read_as: "r_wl with L_b1 (left wheel)",
        why: "(9) sums T over w_l and w_r and (5) is r_wr; (4) is its mirror image, and the paper has no L_b2 for a wheel",
    },
    Reading {
        at: "(14)",
        printed: "L = T − U^c − U^E",
        read_as: "L = T − U^G − U^E",
        why: "U^G is the gravity potential of (10); there is no U^c",
    },
    Reading {
        at: "(16)",
        printed: "(τ_i, τ_r)ᵀ",
        read_as: "u = (τ_l, τ_r)ᵀ",
        why: "the first input acts on φ_l",
    },
    Reading {
        at: "(17)",
        printed: "first row [−sα, cα, 0, 0, 0, 0] (six entries; A has seven columns)",
        read_as: "[−sα, cα, 0, 0, 0, 0, 0]",
        why: "no lateral slip of the axle centre; the only completion that is a constraint on ẋ, ẏ alone",
    },
    Reading {
        at: "(18)",
        printed: "A(q)ᵀ q̇ = 0",
        read_as: "A(q) q̇ = 0",
        why: "A is 3×7 and q̇ 7×1, so only A q̇ is defined (checked as `eq18-orientation`)",
    },
    Reading {
        at: "(20), (30)",
        printed: "L_{b_1}/2R_w",
        read_as: "L_b1/(2 R_w)",
        why: "the rolling constraint of (17) gives R_w φ̇ = ṙ0 ± (L_b1/2) α̇",
    },
    Reading {
        at: "(27) m13",
        printed: "m_{13} \\frac{M_{b_1}H_{b_1} + 2M_{b_2}H_{b_1}}{4}cθ_{b_1} (no '=')",
        read_as: "m13 = (M_b1 H_b1 + 2 M_b2 H_b1)/4 · cθ_b1",
        why: "every other entry of (27) is written 'm_ij = …'",
    },
    Reading {
        at: "(27) m33",
        printed: "J_{b_1y}",
        read_as: "J_b1yy (model parameter `j_b1yy`)",
        why: "(7) has only Jxx, Jyy, Jzz; θ_b1 turns about Y, and m44 has the matching J_b2yy",
    },
    Reading {
        at: "(29) f2",
        printed: "a '\\n' inside the formula, twice",
        read_as: "line breaks of the typesetting; f2 = [five summands]·α̇",
        why: "the summands continue with a sign after each break",
    },
    Reading {
        at: "(26)–(30)",
        printed: "sθ, cθ and sin θ, cos θ mixed",
        read_as: "s = sin, c = cos",
        why: "as stated after (5)",
    },
    Reading {
        at: "(30)",
        printed: "τ_1",
        read_as: "τ_l",
        why: "(16)'s inputs are τ_l, τ_r; '1' is a misprinted 'l'",
    },
    Reading {
        at: "(30)",
        printed: "SE(q)u with three rows: (1/R_w)(τ_1 + τ_r), (L_b1/2R_w)τ_1 − (L_b1/2R_w)τ_r, 0",
        read_as: "rows se1, se2, se3 in order; se4 not printed",
        why: "m is 4×4 and G (25) needs SE 4×2; the rows are taken in print order, so the printed 0 is se3 and se4 is missing (the shape is checked as `eq30-shape`)",
    },
];
