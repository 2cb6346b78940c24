//! A planar chain of rigid links in absolute angles, from which the mass matrix coefficients
//! `cb`, the gravity coefficients `w` and the floating-base mass matrix follow.
//!
//! Every point of the chain sits at `p = sum_j a_j e(q_j)` with `e(q) = (sin q, -cos q)`, the
//! unit vector of a link hanging at angle `q` from the downward vertical (positive forward).
//! For a mass `m` at coefficients `a`, the kinetic energy contributes `m a_i a_j cos(q_i - q_j)`
//! to `M(q)_ij`, so `cb_ij = sum m a_i a_j + delta_ij I_i`, and the potential `m g y` contributes
//! `-g m a_j` to `w_j` (`V = sum_j w_j cos q_j`). A new chain (say the thesis's planned 4-link
//! model with a separate foot) is a new list of links, not new code.

use crate::scalar::Scalar;
use nalgebra::{SMatrix, SVector, Vector2};

/// One rigid link of the chain. Its proximal joint is the ground pivot (origin) when `parent`
/// is `None`, else the distal end of the parent link.
#[derive(Clone, Debug, PartialEq)]
pub struct Link {
    /// Index of the parent link, `None` for a link pivoting on the ground at the origin.
    pub parent: Option<usize>,
    /// `true` if the link points up from its proximal joint at angle 0 (the stance leg),
    /// `false` if it hangs down (swing thigh and shank).
    pub upward: bool,
    /// Proximal to distal joint, m.
    pub length: f64,
    /// Mass, kg.
    pub mass: f64,
    /// Centre of mass, distance from the proximal joint, m.
    pub com: f64,
    /// Inertia about the centre of mass, kg m^2.
    pub inertia: f64,
}

/// A mass of the chain: a link's own mass or a point mass carried by a link.
#[derive(Clone, Debug, PartialEq)]
pub struct Mass<const N: usize> {
    /// The link that carries it (its inertia turns with that link's angle).
    pub link: usize,
    /// kg.
    pub mass: f64,
    /// About its centre, kg m^2 (0 for a point mass).
    pub inertia: f64,
    /// Position coefficients: the mass sits at `sum_j a_j e(q_j)`.
    pub coefficients: SVector<f64, N>,
}

/// A planar chain of `N` links in absolute angles.
#[derive(Clone, Debug, PartialEq)]
pub struct Chain<const N: usize> {
    links: Vec<Link>,
    masses: Vec<Mass<N>>,
}

/// The unit vector of a link at angle `q` (rad): `(sin q, -cos q)`.
pub fn link_direction<T: Scalar>(q: T) -> Vector2<T> {
    Vector2::new(q.sin(), -q.cos())
}

/// The derivative of [`link_direction`] with respect to `q`: `(cos q, sin q)`.
pub fn link_direction_rate<T: Scalar>(q: T) -> Vector2<T> {
    Vector2::new(q.cos(), q.sin())
}

impl<const N: usize> Chain<N> {
    /// Builds the chain from its `N` links (each parent listed before its children) and extra
    /// point masses `(link, distance from that link's proximal joint in m, mass in kg)`.
    ///
    /// # Panics
    /// If `links.len() != N` or a parent does not precede its child: these are programming
    /// errors in a chain description, never reachable from a run file.
    pub fn new(links: Vec<Link>, point_masses: &[(usize, f64, f64)]) -> Self {
        assert!(links.len() == N, "a Chain<{N}> needs {N} links");
        for (i, l) in links.iter().enumerate() {
            assert!(l.parent.is_none_or(|p| p < i), "link {i}: parent must come first");
        }
        let mut chain = Chain {
            links,
            masses: Vec::new(),
        };
        for i in 0..N {
            let l = &chain.links[i];
            let (mass, inertia, com) = (l.mass, l.inertia, l.com);
            let a = chain.point(i, com);
            chain.masses.push(Mass {
                link: i,
                mass,
                inertia,
                coefficients: a,
            });
        }
        for &(link, at, mass) in point_masses {
            let a = chain.point(link, at);
            chain.masses.push(Mass {
                link,
                mass,
                inertia: 0.0,
                coefficients: a,
            });
        }
        chain
    }

    /// The links, in order.
    pub fn links(&self) -> &[Link] {
        &self.links
    }

    /// Every mass of the chain: the links' own, then the point masses.
    pub fn masses(&self) -> &[Mass<N>] {
        &self.masses
    }

    /// Total mass, kg.
    pub fn total_mass(&self) -> f64 {
        self.masses.iter().map(|m| m.mass).sum()
    }

    /// Position coefficients of the point at distance `s` (m) from the proximal joint of `link`.
    pub fn point(&self, link: usize, s: f64) -> SVector<f64, N> {
        let l = &self.links[link];
        let mut a = match l.parent {
            Some(p) => self.point(p, self.links[p].length),
            None => SVector::zeros(),
        };
        a[link] += if l.upward { -s } else { s };
        a
    }

    /// Mass-matrix coefficients: `M(q)_ij = cb_ij cos(q_i - q_j)`, kg m^2.
    pub fn mass_coefficients(&self) -> SMatrix<f64, N, N> {
        self.mass_coefficients_about(&SVector::zeros())
    }

    /// Gravity coefficients `w` (N m) of the potential `V(q) = sum_j w_j cos q_j` for gravity `g`
    /// (m/s^2, pointing down).
    pub fn gravity_coefficients(&self, g: f64) -> SVector<f64, N> {
        -g * self.mass_moments(&SVector::zeros())
    }

    /// `sum m (a - base)` over all masses: the first-moment coefficients about `base`, kg m.
    pub fn mass_moments(&self, base: &SVector<f64, N>) -> SVector<f64, N> {
        let mut s = SVector::zeros();
        for m in &self.masses {
            s += m.mass * (m.coefficients - base);
        }
        s
    }

    /// `cb` of the chain with positions measured from the point `base` (the floating-base block).
    pub fn mass_coefficients_about(&self, base: &SVector<f64, N>) -> SMatrix<f64, N, N> {
        let mut cb = SMatrix::zeros();
        for m in &self.masses {
            let a = m.coefficients - base;
            cb += m.mass * a * a.transpose();
            cb[(m.link, m.link)] += m.inertia;
        }
        cb
    }

    /// Kinetic energy (J) of the masses carried by `links`, at angles `q` (rad) and rates `v`
    /// (rad/s), with velocities measured relative to the moving point `frame` (`None`: ground).
    pub fn kinetic_energy_of(
        &self,
        links: &[usize],
        q: &SVector<f64, N>,
        v: &SVector<f64, N>,
        frame: Option<&SVector<f64, N>>,
    ) -> f64 {
        let zero = SVector::zeros();
        let f = frame.unwrap_or(&zero);
        self.masses
            .iter()
            .filter(|m| links.contains(&m.link))
            .map(|m| {
                let vel = velocity(&(m.coefficients - f), q, v);
                0.5 * m.mass * vel.norm_squared() + 0.5 * m.inertia * v[m.link].powi(2)
            })
            .sum()
    }

    /// Potential energy `sum m g y` (J) of the masses carried by `links`, y = 0 at the origin.
    pub fn potential_energy_of(&self, links: &[usize], q: &SVector<f64, N>, g: f64) -> f64 {
        self.masses
            .iter()
            .filter(|m| links.contains(&m.link))
            .map(|m| m.mass * g * position(&m.coefficients, q).y)
            .sum()
    }

    /// The floating-base mass matrix (`M = N + 2` coordinates: base x, base y, then the angles)
    /// with the base at the point of coefficients `base`, kg and kg m^2 blocks, at angles `q`
    /// (rad; any [`Scalar`], a dual number for its derivative).
    pub fn floating_mass_matrix<T: Scalar, const M: usize>(
        &self,
        base: &SVector<f64, N>,
        q: &SVector<T, N>,
    ) -> SMatrix<T, M, M> {
        const { assert!(M == N + 2, "floating base adds two coordinates") };
        let cb = self.mass_coefficients_about(base);
        let moments = self.mass_moments(base);
        let mut w = SMatrix::<T, M, M>::zeros();
        w[(0, 0)] = T::of(self.total_mass());
        w[(1, 1)] = T::of(self.total_mass());
        for j in 0..N {
            let r = link_direction_rate(q[j]) * T::of(moments[j]);
            w[(0, 2 + j)] = r.x;
            w[(2 + j, 0)] = r.x;
            w[(1, 2 + j)] = r.y;
            w[(2 + j, 1)] = r.y;
            for i in 0..N {
                w[(2 + i, 2 + j)] = T::of(cb[(i, j)]) * (q[i] - q[j]).cos();
            }
        }
        w
    }

    /// The 2 x M Jacobian of the point of coefficients `a` in floating-base coordinates
    /// with the base at `base`, at angles `q` (rad).
    pub fn floating_point_jacobian<T: Scalar, const M: usize>(
        a: &SVector<f64, N>,
        base: &SVector<f64, N>,
        q: &SVector<T, N>,
    ) -> SMatrix<T, 2, M> {
        const { assert!(M == N + 2, "floating base adds two coordinates") };
        let mut j = SMatrix::<T, 2, M>::zeros();
        j[(0, 0)] = T::one();
        j[(1, 1)] = T::one();
        for k in 0..N {
            let r = link_direction_rate(q[k]) * T::of(a[k] - base[k]);
            j[(0, 2 + k)] = r.x;
            j[(1, 2 + k)] = r.y;
        }
        j
    }

    /// Floating-base velocity `(base velocity, v)` (m/s, rad/s) of a motion with the chain's own
    /// origin fixed, at angles `q` (rad) and rates `v` (rad/s).
    pub fn floating_velocity<T: Scalar, const M: usize>(
        base: &SVector<f64, N>,
        q: &SVector<T, N>,
        v: &SVector<T, N>,
    ) -> SVector<T, M> {
        const { assert!(M == N + 2, "floating base adds two coordinates") };
        let vb = velocity(base, q, v);
        let mut out = SVector::<T, M>::zeros();
        out[0] = vb.x;
        out[1] = vb.y;
        for k in 0..N {
            out[2 + k] = v[k];
        }
        out
    }
}

/// Position (m) of the point of coefficients `a` at angles `q`.
pub fn position<const N: usize>(a: &SVector<f64, N>, q: &SVector<f64, N>) -> Vector2<f64> {
    (0..N).fold(Vector2::zeros(), |p, j| p + a[j] * link_direction(q[j]))
}

/// Velocity (m/s) of the point of coefficients `a` at angles `q` (rad) and rates `v` (rad/s).
pub fn velocity<T: Scalar, const N: usize>(a: &SVector<f64, N>, q: &SVector<T, N>, v: &SVector<T, N>) -> Vector2<T> {
    (0..N).fold(Vector2::zeros(), |p, j| {
        p + link_direction_rate(q[j]) * (T::of(a[j]) * v[j])
    })
}
