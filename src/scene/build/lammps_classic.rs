//! `law = "lammps_gran_hooke"`, `"lammps_gran_hooke_history"` and
//! `"lammps_gran_hertz_history"`: LAMMPS's classic pair styles, their
//! argument list checked as LAMMPS's `settings()` checks it.

use super::checks::{R, non_negative, positive};
use crate::error::SceneError;
use crate::laws::ClassicArgs;
use crate::scene::spec::ClassicSpec;

/// The arguments of `c`, resolved (`NULL`s, `dampflag`). `history`: the
/// style keeps a shear history, whose Coulomb rescale divides by kt, so kt
/// must be positive (gran/hooke reads kt but never uses it).
pub(super) fn classic(f: &str, c: &ClassicSpec, history: bool) -> R<ClassicArgs> {
    let kn = positive(&format!("{f}.kn"), c.kn)?;
    let kt = match c.kt {
        Some(kt) if history => Some(positive(&format!("{f}.kt"), kt).map_err(|e| {
            SceneError::new(
                format!("{f}.kt"),
                format!("{} (the Coulomb rescale of the shear history divides by kt)", e.reason),
            )
        })?),
        Some(kt) => Some(non_negative(&format!("{f}.kt"), kt)?),
        None => None,
    };
    let gamma_n = non_negative(&format!("{f}.gamma_n"), c.gamma_n)?;
    let gamma_t = c
        .gamma_t
        .map(|g| non_negative(&format!("{f}.gamma_t"), g))
        .transpose()?;
    let xmu = non_negative(&format!("{f}.xmu"), c.xmu)?;
    if xmu > 10000.0 {
        return Err(SceneError::new(
            format!("{f}.xmu"),
            format!("must be at most 10000 (LAMMPS refuses more), got {xmu}"),
        ));
    }
    let dampflag = match c.dampflag {
        0 => false,
        1 => true,
        d => {
            return Err(SceneError::new(
                format!("{f}.dampflag"),
                format!("must be 0 (no tangential damping) or 1, got {d}"),
            ));
        }
    };
    Ok(ClassicArgs::new(
        kn,
        kt,
        gamma_n,
        gamma_t,
        xmu,
        dampflag,
        c.limit_damping,
    ))
}
