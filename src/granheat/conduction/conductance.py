"""Pair conductance models of the thermal network: pure vectorised functions, SI units.

Each function takes arrays (broadcast together) and returns conductances [W/K] between two
particles, or between a particle and a plane wall (pass ``r2 = inf``; the distance is then
from the sphere centre to the wall plane). A pair conducts through three parallel paths:

* solid contact through the contact circle (:func:`contact_conductance`),
* gas in the gap around the contact, in series with the solid under it
  (:func:`gas_gap_conductance`), with the Smoluchowski temperature jump,
* short-range radiation across the gap (:func:`radiation_conductance`).

Each pair owns a "facet", the part of the boundary between the two particle cells through
which its heat passes, represented by a disc of radius ``facet_radius`` normal to the line
of centres (see :func:`granheat.conduction.network.facet_radii`).
"""

import numpy as np

_GAUSS_X, _GAUSS_W = np.polynomial.legendre.leggauss(24)


def _arrays(*values):
    return np.broadcast_arrays(*[np.asarray(v, dtype=float) for v in values])


def effective_radius(r1, r2):
    """Hertz effective radius R* = r1 r2/(r1 + r2) [m]; R* = r1 against a plane (r2 = inf)."""
    r1, r2 = _arrays(r1, r2)
    with np.errstate(invalid="ignore"):
        return np.where(np.isinf(r2), r1, r1 * r2 / (r1 + r2))


def contact_radius(r1, r2, overlap, modulus_ratio=1.0, exponent=1.0 / 3.0):
    """Contact radius a [m] of two spheres (or a sphere and a plane, r2 = inf) pressed
    together with ``overlap`` delta [m] (<= 0: no contact, a = 0).

    Hertz: a_sim = sqrt(R* delta). A DEM with a softened Young's modulus E_sim overlaps too
    much; the real contact radius at the same load is a = a_sim (E_sim/E_real)^(1/3),
    because a = (3 F R*/(4 E*))^(1/3) at fixed load F (enduring contacts of a dense, slowly
    sheared bed carry the weight above them). ``modulus_ratio`` = E_sim/E_real [-];
    ``exponent`` = 1/5 gives instead the correction for collisional contacts at equal impact
    velocity (a ~ E^(-1/5), e.g. Morris et al., Int. J. Heat Mass Transfer 2016).
    """
    r1, r2, overlap = _arrays(r1, r2, overlap)
    a = np.sqrt(effective_radius(r1, r2) * np.clip(overlap, 0.0, None))
    return a * float(modulus_ratio) ** float(exponent)


def contact_conductance(a, k1, k2=None):
    """Conductance of a circular contact of radius ``a`` [m] between two half-spaces of
    conductivity ``k1``, ``k2`` [W/m/K] (k2 = k1 by default; k2 = inf: an isothermal wall)
    [W/K]: H = 4 a/(1/k1 + 1/k2), i.e. 2 k_s a for two equal spheres (Holm; Batchelor &
    O'Brien 1977, Eq. 4.12 form). Valid for a << r and H >> the gas conductance of the
    contact region (a k_s/(r k_g) >> 1); at smaller contacts it still adds correctly in
    parallel with :func:`gas_gap_conductance`, which starts at the contact circle."""
    a, k1 = _arrays(a, k1)
    k2 = k1 if k2 is None else np.asarray(k2, dtype=float)
    return 4.0 * a / (1.0 / k1 + 1.0 / k2)


def overlap_circle_radius(r1, r2, distance):
    """Radius of the circle where two spheres (or a sphere and a plane, r2 = inf) intersect
    [m]; zero when they do not. ``distance`` [m]: between centres, or centre to plane."""
    r1, r2, d = _arrays(r1, r2, distance)
    with np.errstate(invalid="ignore", divide="ignore"):
        x1 = np.where(np.isinf(r2), d, (d**2 + r1**2 - r2**2) / (2.0 * d))
        gap = np.where(np.isinf(r2), d - r1, d - r1 - r2)
    return np.where(gap < 0.0, np.sqrt(np.clip(r1**2 - x1**2, 0.0, None)), 0.0)


def gas_gap_conductance(r1, r2, distance, facet_radius, k_solid, k_gas, jump_length=0.0,
                        spreading=1.0, plane_surface=True):
    """Conduction through the gas around the contact of two spheres, in series with the
    solid beneath it [W/K] (particle-fluid-particle path).

    Parallel-column model in the spirit of Cheng, Yu & Zulli (Chem. Eng. Sci. 54, 4199,
    1999) and Zhou, Yu & Zulli (AIChE J. 55, 868, 2009): the disc of radius ``facet_radius``
    r_f [m] around the line of centres is cut into coaxial annular columns that run from
    the plane through one centre to the plane through the other (to the wall plane for
    r2 = inf). A column at radius r crosses solid, the gas gap g(r) = d - z1 - z2 with
    z_i = sqrt(r_i^2 - r^2), and solid again:

        G = int_{r_c}^{r_f} 2 pi r dr / [ (s1 + s2)/k_s + (g + n l/2)/k_g ],

    from the intersection circle r_c (contact area is :func:`contact_conductance`'s).
    n (0, 1, 2) is the number of particle or wall surfaces the column meets and l the
    Smoluchowski ``jump_length`` [m]
    (:func:`~granheat.conduction.properties.modified_mean_free_path`). The solid path is s_i =
    min(z_i, spreading * r): heat that crosses the gap at radius r near a contact spreads into
    the particle within a depth of order r, not along the whole column (the constriction that
    gives Batchelor & O'Brien's pi ln(alpha^2) near-contact conductance for alpha = k_s/k_g >> 1
    instead of the pi ln alpha of straight columns); ``spreading`` = inf restores straight
    columns. An isothermal wall adds no solid resistance. A plane with ``plane_surface`` False
    is a cut through the bed (the isothermal face of a sample), not a surface: the columns meet
    no surface there and take no temperature jump from it. Valid for gaps below about one
    radius, rarefaction in the temperature-jump regime (l well below the gaps that carry the
    heat) and any k_s/k_g. ``distance`` [m] is centre to centre, or centre to wall plane;
    conductivities [W/m/K].
    """
    r1, r2, d, rf, ks, kg, l, wall = _arrays(r1, r2, distance, facet_radius, k_solid, k_gas,
                                             jump_length, plane_surface)
    shape = r1.shape
    flat = [v.ravel() for v in (r1, r2, d, rf, ks, kg, l, wall)]
    total = np.empty(flat[0].size)
    # the quadrature holds 24 values per pair in each of a dozen temporaries: a block of
    # pairs at a time keeps them in the cache (about 0.3 kB per pair instead of 3 kB per
    # pair for the whole set at once)
    for start in range(0, total.size, _BLOCK):
        block = slice(start, start + _BLOCK)
        total[block] = _gas_gap_block(*(v[block] for v in flat), spreading)
    return total.reshape(shape)


# pairs per block of :func:`gas_gap_conductance` (its temporaries: 24 x 2048 x 8 B = 0.4 MB)
_BLOCK = 2048


def _gas_gap_block(r1, r2, d, rf, ks, kg, l, wall, spreading):
    """:func:`gas_gap_conductance` of 1-D arrays of pairs [W/K]."""
    plane = np.isinf(r2)
    rc = overlap_circle_radius(r1, r2, d)
    rmin = np.where(plane, r1, np.minimum(r1, r2))
    gap0 = np.where(plane, d - r1, d - r1 - r2)
    # characteristic width of the near-contact peak: the gas gap reaches the cut-off length
    # (gap + jump + solid spreading length) at r ~ sqrt(R* x): integrate in log(r - r_c)
    rstar = effective_radius(r1, r2)
    scale = np.clip(gap0, 0.0, None) + l + rstar * kg / ks
    width = np.clip(np.sqrt(rstar * scale), 1e-9 * rmin, None)
    span = np.clip(rf - rc, 0.0, None)
    top = np.log1p(span / width)
    t = 0.5 * (_GAUSS_X[:, None] + 1.0) * top[None, :]
    grow = np.exp(t)
    r = rc + width * (grow - 1.0)
    rr = r * r
    # a plane (r2 = inf) has z2 = 0; a wall meets every column, a cut none
    z1 = np.sqrt(np.clip(r1 * r1 - rr, 0.0, None))
    z2 = np.sqrt(np.clip(np.where(plane, 0.0, r2 * r2) - rr, 0.0, None))
    reach = spreading * r
    solid = np.minimum(z1, reach) + np.minimum(z2, reach)
    gas = np.clip(d - z1 - z2, 0.0, None)
    surfaces = (r < r1).astype(float) + np.where(plane, wall, r < r2)
    resistance = solid / ks + (gas + (0.5 * l) * surfaces) / kg
    integrand = (2.0 * np.pi * width) * r * grow / resistance
    # einsum, not BLAS: a threaded BLAS call waits for a busy core on a loaded machine
    total = 0.5 * top * np.einsum("k,km->m", _GAUSS_W, integrand)
    return np.where(span > 0.0, total, 0.0)


def body_resistance(r1, r2, k_solid, coefficient=0.22, neighbours1=6, neighbours2=6):
    """Resistance of the particle bodies in series with a pair's contact, gas and radiation
    paths [K/W]: R_b = c n1/(6 k_s r1) + c n2/(6 k_s r2) (an isothermal wall, r2 = inf, adds
    none), with n_i the number of network neighbours of particle i (walls included).

    The parallel-path models treat each particle as isothermal up to its surface; at
    moderate k_s/k_g the conduction inside the particle from its centre to the contact
    region is not negligible. Its size follows from dimensional analysis (a body of size r
    and conductivity k_s: conductance ~ k_s r/c). The body is one conductor shared by all
    the pair paths of the particle: giving each of n pairs the full k_s r/c in series would
    let the body conduct n times as much when it has more neighbours, so each pair gets
    the share 6/n of it (6: the simple cubic lattice on which c was set; an argument made
    here, not a published form). The ``coefficient`` c = 0.22 [-] was calibrated once
    against the resolved voxel solution for a simple cubic array with k_s/k_g = 10 and is
    checked elsewhere (k_s/k_g = 100, random packings: tests/test_conduction_network.py).

    The share holds for heat that enters and leaves a particle through many parallel
    edges: the particle's resistance from its in-edges to its out-edges is then the same
    for any n. The edge to a wall is not one of many parallel paths: all the heat that
    enters a first-layer particle from the wall crosses it. The network therefore gives a
    wall edge the body of one side of a particle on the lattice where c was set, n = 6
    (c/(k_s r)), whatever the particle's other neighbours; with n it would grow with the
    number of neighbours above the particle (docs/conduction.md, "The jump checked against
    the resolved voxel solution").
    ``r1``, ``r2`` [m], ``k_solid`` [W/m/K], ``neighbours1``, ``neighbours2`` [-]."""
    r1, r2, ks, n1, n2 = _arrays(r1, r2, k_solid, neighbours1, neighbours2)
    with np.errstate(divide="ignore"):
        return coefficient / 6.0 * (n1 / (ks * r1)
                                    + np.where(np.isinf(r2), 0.0, n2 / (ks * r2)))


def radiation_conductance(r1, r2, facet_radius, exchange_coefficient):
    """Short-range radiation between neighbours [W/K]: the two surfaces facing each other
    across the facet exchange as close parallel grey plates over the disc of radius
    min(r1, r2, r_f) [m] (the sphere's projection within the facet): G = h_r pi r^2, with
    ``exchange_coefficient`` h_r = 4 sigma T^3/(1/e1 + 1/e2 - 1) [W/m2/K]
    (:func:`~granheat.conduction.properties.radiative_exchange_coefficient`). Valid for
    gaps much smaller than the particle (near neighbours) and an optically thick bed of
    opaque particles; radiation to non-neighbours through the voids is neglected, so the
    model falls short of the bed radiation at high T d (see docs/conduction.md)."""
    r1, r2, rf, h = _arrays(r1, r2, facet_radius, exchange_coefficient)
    disc = np.minimum(np.minimum(r1, r2), rf)
    return h * np.pi * disc**2


__all__ = ["body_resistance", "contact_conductance", "contact_radius", "effective_radius",
           "gas_gap_conductance", "overlap_circle_radius", "radiation_conductance"]
