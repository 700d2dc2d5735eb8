//! The assembled matrices of a model: [`System`], checked on construction.

use nalgebra::{DMatrix, DVector};

use crate::error::{Error, Result};

/// Relative tolerance of the symmetry check of `M`, `C` and `K`: an entry pair
/// may differ by this fraction of the matrix's largest entry (rounding of the
/// assembly sums, far below any modelling difference).
pub const SYMMETRY_TOLERANCE: f64 = 1e-12;

/// The matrices of a [`System`], given to [`System::new`] to be checked.
///
/// `n` is the number of DoFs and `nb` the number of independent base motions;
/// the shapes are stated on each field.
#[derive(Debug, Clone, PartialEq)]
pub struct SystemParts {
    /// Mass matrix `M` (n × n; kg and kg·m²): symmetric positive definite.
    pub mass: DMatrix<f64>,
    /// Damping matrix `C` (n × n; N·s/m, N·m·s/rad and mixed): symmetric.
    pub damping: DMatrix<f64>,
    /// Stiffness matrix `K` (n × n; N/m, N·m/rad and mixed): symmetric.
    pub stiffness: DMatrix<f64>,
    /// Input stiffness `Kb` (n × nb): generalized force on the DoFs per unit
    /// base displacement.
    pub input_stiffness: DMatrix<f64>,
    /// Input damping `Cb` (n × nb): generalized force per unit base velocity.
    pub input_damping: DMatrix<f64>,
    /// Input mass `Mb` (n × nb): generalized force per unit base acceleration
    /// (the inertia a body rigidly tied to a base receives); zero when every
    /// body is joined to the bases by spring–dampers only.
    pub input_mass: DMatrix<f64>,
    /// Base stiffness `Kbb` (nb × nb): force on the bases per unit base
    /// displacement with the DoFs held.
    pub base_stiffness: DMatrix<f64>,
    /// Base damping `Cbb` (nb × nb).
    pub base_damping: DMatrix<f64>,
    /// Base mass `Mbb` (nb × nb; kg): force on the bases per unit base
    /// acceleration with the DoFs held — the inertia that moves rigidly with
    /// the bases (`PᵀMP` of a body welded to a base, or held to it in some
    /// direction by a slider). Symmetric positive semi-definite; zero when
    /// every body is joined to the bases by spring–dampers only.
    pub base_mass: DMatrix<f64>,
    /// Labels of the DoFs, in the order of `q` (n labels).
    pub dof_labels: Vec<String>,
    /// Labels of the independent base motions, in the order of `u` (nb labels).
    pub base_labels: Vec<String>,
}

/// The assembled linear system
/// `M q'' + C q' + K q = Kb u + Cb u' + Mb u''`, with `q` the body DoFs and
/// `u` the independent base motions.
///
/// The force the bases exert on the system, along each base motion, is
/// `F = Kbb u + Cbb u' + Mbb u'' − Kbᵀ q − Cbᵀ q' − Mbᵀ q''` (the
/// driving-point force that apparent mass and impedance divide by the base
/// motion); `Mb` and `Mbb` are the inertia of bodies tied to a base by
/// joints, zero without joints.
///
/// The system is linearized about static equilibrium: gravity preloads the
/// springs but, being constant, drops out of the motion about that state.
///
/// A `System` exists only through [`System::new`], which checks shapes,
/// finiteness, the symmetry of `M`, `C`, `K` and `Mbb`, that `M` is positive
/// definite and `Mbb` positive semi-definite; every solver may rely on these.
#[derive(Debug, Clone, PartialEq)]
pub struct System {
    parts: SystemParts,
    mass_is_diagonal: bool,
}

impl System {
    /// Checks the matrices and builds the system.
    ///
    /// # Errors
    /// [`Error::MatrixShape`] for a matrix or label list of the wrong size,
    /// [`Error::BadMatrix`] for a non-finite entry, an asymmetric pair in `M`,
    /// `C`, `K` or `Mbb`, an `M` that is not positive definite or an `Mbb`
    /// that is not positive semi-definite — each naming the matrix and the
    /// entry.
    pub fn new(parts: SystemParts) -> Result<System> {
        let n = parts.dof_labels.len();
        let nb = parts.base_labels.len();
        let shapes: [(&'static str, &DMatrix<f64>, (usize, usize)); 9] = [
            ("M", &parts.mass, (n, n)),
            ("C", &parts.damping, (n, n)),
            ("K", &parts.stiffness, (n, n)),
            ("Kb", &parts.input_stiffness, (n, nb)),
            ("Cb", &parts.input_damping, (n, nb)),
            ("Mb", &parts.input_mass, (n, nb)),
            ("Kbb", &parts.base_stiffness, (nb, nb)),
            ("Cbb", &parts.base_damping, (nb, nb)),
            ("Mbb", &parts.base_mass, (nb, nb)),
        ];
        if n == 0 {
            return Err(Error::MatrixShape {
                matrix: "M",
                expected: (1, 1),
                found: (0, 0),
            });
        }
        for (matrix, m, expected) in shapes {
            if m.shape() != expected {
                return Err(Error::MatrixShape {
                    matrix,
                    expected,
                    found: m.shape(),
                });
            }
            for j in 0..m.ncols() {
                for i in 0..m.nrows() {
                    let value = m[(i, j)];
                    if !value.is_finite() {
                        return Err(Error::BadMatrix {
                            matrix,
                            row: i,
                            col: j,
                            value,
                            problem: "is not finite",
                        });
                    }
                }
            }
        }
        for (matrix, m) in [
            ("M", &parts.mass),
            ("C", &parts.damping),
            ("K", &parts.stiffness),
            ("Mbb", &parts.base_mass),
        ] {
            let tol = SYMMETRY_TOLERANCE * m.amax();
            for j in 0..m.ncols() {
                for i in j + 1..m.nrows() {
                    if (m[(i, j)] - m[(j, i)]).abs() > tol {
                        return Err(Error::BadMatrix {
                            matrix,
                            row: i,
                            col: j,
                            value: m[(i, j)],
                            problem: "differs from its transpose entry (the matrix must be symmetric)",
                        });
                    }
                }
            }
        }
        if let Some(j) = first_failed_pivot(&parts.mass) {
            return Err(Error::BadMatrix {
                matrix: "M",
                row: j,
                col: j,
                value: parts.mass[(j, j)],
                problem: "ends a leading block that is not positive definite \
                          (the mass matrix must be positive definite)",
            });
        }
        if let Some((j, value)) = negative_direction(&parts.base_mass) {
            return Err(Error::BadMatrix {
                matrix: "Mbb",
                row: j,
                col: j,
                value,
                problem: "is the largest entry of a direction of negative inertia \
                          (the base mass matrix must be positive semi-definite)",
            });
        }
        let mass_is_diagonal = (0..n).all(|j| (0..n).all(|i| i == j || parts.mass[(i, j)] == 0.0));
        Ok(System {
            parts,
            mass_is_diagonal,
        })
    }

    /// The checked matrices, given back (to change one and build again).
    pub fn into_parts(self) -> SystemParts {
        self.parts
    }

    /// Mass matrix `M` (n × n), symmetric positive definite.
    pub fn mass(&self) -> &DMatrix<f64> {
        &self.parts.mass
    }

    /// Damping matrix `C` (n × n), symmetric.
    pub fn damping(&self) -> &DMatrix<f64> {
        &self.parts.damping
    }

    /// Stiffness matrix `K` (n × n), symmetric.
    pub fn stiffness(&self) -> &DMatrix<f64> {
        &self.parts.stiffness
    }

    /// Input stiffness `Kb` (n × nb).
    pub fn input_stiffness(&self) -> &DMatrix<f64> {
        &self.parts.input_stiffness
    }

    /// Input damping `Cb` (n × nb).
    pub fn input_damping(&self) -> &DMatrix<f64> {
        &self.parts.input_damping
    }

    /// Input mass `Mb` (n × nb).
    pub fn input_mass(&self) -> &DMatrix<f64> {
        &self.parts.input_mass
    }

    /// Base stiffness `Kbb` (nb × nb).
    pub fn base_stiffness(&self) -> &DMatrix<f64> {
        &self.parts.base_stiffness
    }

    /// Base damping `Cbb` (nb × nb).
    pub fn base_damping(&self) -> &DMatrix<f64> {
        &self.parts.base_damping
    }

    /// Base mass `Mbb` (nb × nb; kg), symmetric positive semi-definite: the
    /// inertia carried rigidly by the bases (zero without joints).
    pub fn base_mass(&self) -> &DMatrix<f64> {
        &self.parts.base_mass
    }

    /// Labels of the DoFs, in the order of `q`: `body.z`, `body.x`, `body.pitch`.
    pub fn dof_labels(&self) -> &[String] {
        &self.parts.dof_labels
    }

    /// Labels of the independent base motions, in the order of `u`: `seat.z`,
    /// `seat.x`. Only directions some element acts along are present.
    pub fn base_labels(&self) -> &[String] {
        &self.parts.base_labels
    }

    /// Whether every off-diagonal entry of `M` is exactly zero.
    pub fn mass_is_diagonal(&self) -> bool {
        self.mass_is_diagonal
    }

    /// Number of DoFs.
    pub fn n_dofs(&self) -> usize {
        self.parts.dof_labels.len()
    }

    /// Number of independent base motions.
    pub fn n_bases(&self) -> usize {
        self.parts.base_labels.len()
    }

    /// Index of a DoF label such as `head.z`.
    pub fn dof_index(&self, label: &str) -> Option<usize> {
        self.parts.dof_labels.iter().position(|l| l == label)
    }

    /// Index of an input: `seat.z`, `seat.x`, or `seat` for `seat.z`.
    pub fn base_index(&self, label: &str) -> Option<usize> {
        let labels = &self.parts.base_labels;
        labels.iter().position(|l| l == label).or_else(|| {
            let vertical = format!("{label}.z");
            labels.iter().position(|l| *l == vertical)
        })
    }

    /// Mass matrix diagonal as a vector.
    pub fn mass_diagonal(&self) -> DVector<f64> {
        self.parts.mass.diagonal()
    }
}

/// For a symmetric `m` with an eigenvalue below `−SYMMETRY_TOLERANCE` of its
/// largest magnitude (beyond the eigenvalues' rounding, about `ε‖m‖`): the
/// index of the largest component of that eigenvector and the diagonal entry
/// there; `None` for a positive semi-definite `m`.
fn negative_direction(m: &DMatrix<f64>) -> Option<(usize, f64)> {
    if m.nrows() == 0 || m.amax() == 0.0 {
        return None;
    }
    let eig = m.clone().symmetric_eigen();
    let scale = eig.eigenvalues.amax();
    let (k, least) =
        eig.eigenvalues
            .iter()
            .copied()
            .enumerate()
            .fold(
                (0, f64::INFINITY),
                |a, (k, v)| if v < a.1 { (k, v) } else { a },
            );
    if least >= -SYMMETRY_TOLERANCE * scale {
        return None;
    }
    let j = eig.eigenvectors.column(k).iamax();
    Some((j, m[(j, j)]))
}

/// The first pivot at which the Cholesky factorization of the symmetric `m`
/// fails (a leading block that is not positive definite), or `None`.
fn first_failed_pivot(m: &DMatrix<f64>) -> Option<usize> {
    let n = m.nrows();
    let mut l = DMatrix::<f64>::zeros(n, n);
    for j in 0..n {
        let d = m[(j, j)] - (0..j).map(|k| l[(j, k)] * l[(j, k)]).sum::<f64>();
        if !(d > 0.0 && d.is_finite()) {
            return Some(j);
        }
        let djj = d.sqrt();
        l[(j, j)] = djj;
        for i in j + 1..n {
            let s = m[(i, j)] - (0..j).map(|k| l[(i, k)] * l[(j, k)]).sum::<f64>();
            l[(i, j)] = s / djj;
        }
    }
    None
}
