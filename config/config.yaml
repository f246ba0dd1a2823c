# Configuration of the figure pipeline (Patil, DasGupta & Eriksson 2015).
# Every key is documented (type, units, allowed range) in workflow/schemas/config.schema.yaml.
# All quantities are non-dimensional (eq. 14 of the paper).

# Physical defaults, used by every panel that does not set them.
defaults:
  k: 50      # substrate stiffness K Rf^2/(C1 h)
  l: 0.5     # substrate height L/Rf

# Numerical settings (membrane_contact.Settings; unknown keys are passed through).
solver:
  method: fast      # fast (Newton shooting) | paper (nested bisection, secs. 3.1-3.3)
  n: 100            # intervals of the material grid on [0, 1/beta]
  residual_tol: 1.0e-12   # fast: max-norm of the edge residual
  newton_max_iter: 40     # fast: Newton-Broyden iterations per state
  bracket_rtol: 1.0e-12   # paper: relative bracket width at which a bisection stops
  pressure_rtol: 1.0e-12  # paper: landing on a listed pressure
  max_halvings: 160       # paper: halvings per bisection
  x0_frac: 0.01
  lock_points: 4    # adhesive history scheme: 4-node stencil, fourth order in the edge advance
  path_step: 0.02   # continuation step (scaled t0/l, p/p_end): ~100 states per path

# The figures `snakemake` (rule all) builds.
targets: [fig01, fig02, fig03, fig04, fig05, fig06, fig07, fig08, fig09, fig10, fig11, fig12]

# One entry per figure, one per panel (FIGURES.md). Each panel (or each curve of fig06) is one run,
# named <figure><panel>[_<curve>]; deflation and peel runs get a parent run <name>_inflation.
figures:
  fig01:
    paper_figure: 1
    caption: >-
      Schematic of the problem, drawn from computed profiles (MR, alpha = 0.1, beta = 2, k = 50,
      l = 0.5): (a) undeformed membrane of radius 1/beta, (b) pre-stretched to radius 1, (c) inflated
      in adhesive contact with the substrate (p = 8.49), (d) deflated with the contact zone held
      (p = 2.2).
    panels:
      c: {alpha: 0.1, beta: 2, contact: adhesive, stage: inflation, pressures: [8.49]}
      d: {alpha: 0.1, beta: 2, contact: adhesive, stage: deflation, p_start: 8.49, pressures: [2.2]}
  fig02:
    paper_figure: 2
    caption: >-
      Local geometry at the contact edge during an infinitesimal peel: the membrane section OABC
      before peeling and O'A'B'C after, both computed: an adhesive deflation state (MR, alpha = 0.1,
      beta = 1, p = 1.4, deflated from p = 3.477) and the same state with its contact zone peeled
      by dx* = 0.03 at the edge (exaggerated from the infinitesimal dS of eq. 25 to be visible).
    panels:
      a: {alpha: 0.1, beta: 1, contact: adhesive, stage: deflation, p_start: 3.477, pressures: [1.4],
          peel_dx: 0.03}
  fig03:
    paper_figure: 3
    caption: >-
      Frictionless inflation against the substrate (MR, alpha = 0.1, k = 50, l = 0.5): profiles
      eta(rho) at the listed pressures, dotted paths of material points, undeformed substrate dashed.
      (a) beta = 1, (b) beta = 2.
    panels:
      a: {alpha: 0.1, beta: 1, contact: frictionless, stage: inflation,
          pressures: [0.409, 1.659, 4.83, 7.10]}
      b: {alpha: 0.1, beta: 2, contact: frictionless, stage: inflation,
          pressures: [2.66, 4.49, 6.81, 8.63]}
  fig04:
    paper_figure: 4
    caption: >-
      Adhesive inflation (MR, alpha = 0.1, k = 50, l = 0.5): profiles eta(rho) at the listed
      pressures and paths of material points. (a) beta = 1, (b) beta = 2.
    panels:
      a: {alpha: 0.1, beta: 1, contact: adhesive, stage: inflation,
          pressures: [0.408, 2.094, 2.833, 3.477]}
      b: {alpha: 0.1, beta: 2, contact: adhesive, stage: inflation,
          pressures: [2.66, 4.49, 6.16, 8.49]}
  fig05:
    paper_figure: 5
    caption: >-
      Adhesive deflation without peeling (MR, alpha = 0.1, k = 50, l = 0.5) from the end state of
      Fig. 4: profiles eta(rho), paths of material points, contact boundary marked.
      (a) beta = 1 from p = 3.477, (b) beta = 2 from p = 8.49.
    panels:
      a: {alpha: 0.1, beta: 1, contact: adhesive, stage: deflation, p_start: 3.477,
          pressures: [3.2, 2.4, 1.4, 0.6]}
      b: {alpha: 0.1, beta: 2, contact: adhesive, stage: deflation, p_start: 8.49,
          pressures: [6.43, 4.2, 2.2, 0.2]}
  fig06:
    paper_figure: 6
    caption: >-
      Profiles at one pressure, beta = 1 and 2, frictionless and adhesive inflation (k = 50,
      l = 0.5): (a) NH, alpha = 0, p = 4; (b) MR, alpha = 0.1, p = 6.
    panels:
      a:
        alpha: 0
        stage: inflation
        pressures: [4]
        curves:
          - {name: b1_frictionless, beta: 1, contact: frictionless}
          - {name: b1_adhesive, beta: 1, contact: adhesive}
          - {name: b2_frictionless, beta: 2, contact: frictionless}
          - {name: b2_adhesive, beta: 2, contact: adhesive}
      b:
        alpha: 0.1
        stage: inflation
        pressures: [6]
        curves:
          - {name: b1_frictionless, beta: 1, contact: frictionless}
          - {name: b1_adhesive, beta: 1, contact: adhesive}
          - {name: b2_frictionless, beta: 2, contact: frictionless}
          - {name: b2_adhesive, beta: 2, contact: adhesive}
  fig07:
    paper_figure: 7
    caption: >-
      Frictionless inflation, MR, alpha = 0.1, beta = 1, k = 50, l = 0.5: (a) principal stretches
      lam1 (solid) and lam2 (dashed) vs X = beta x at the listed pressures; (b) radius X_iso of the
      isotropic zone around the pole (abs(lam1 - lam2) <= 1e-4) vs pressure, contact onset marked.
    panels:
      a: {alpha: 0.1, beta: 1, contact: frictionless, stage: inflation,
          pressures: [0, 1.64, 4.82, 5.95]}
      b: {alpha: 0.1, beta: 1, contact: frictionless, stage: inflation, pressures: [], p_end: 7}
  fig08:
    paper_figure: 8
    caption: >-
      Adhesive inflation, MR, alpha = 0.1, beta = 1, k = 50, l = 0.5: (a) lam1 and (b) lam2 vs
      X = beta x at the listed pressures.
    panels:
      a: {alpha: 0.1, beta: 1, contact: adhesive, stage: inflation,
          pressures: [0.95, 2.83, 3.26, 3.47]}
      b: {alpha: 0.1, beta: 1, contact: adhesive, stage: inflation,
          pressures: [0.95, 2.83, 3.26, 3.47]}
  fig09:
    paper_figure: 9
    caption: >-
      Adhesive deflation from p = 3.477, MR, alpha = 0.1, beta = 1, k = 50, l = 0.5: (a) lam1 and
      (b) lam2 vs X = beta x at the listed pressures.
    panels:
      a: {alpha: 0.1, beta: 1, contact: adhesive, stage: deflation, p_start: 3.477,
          pressures: [0.6, 1.4, 2.4, 3.2]}
      b: {alpha: 0.1, beta: 1, contact: adhesive, stage: deflation, p_start: 3.477,
          pressures: [0.6, 1.4, 2.4, 3.2]}
  fig10:
    paper_figure: 10
    caption: >-
      Contact stress sigma (eq. 26) vs X = beta x over the contact zone, MR, alpha = 0.1, beta = 1,
      k = 50, l = 0.5: (a) frictionless inflation, (b) adhesive inflation, (c) adhesive deflation
      from p = 3.477.
    panels:
      a: {alpha: 0.1, beta: 1, contact: frictionless, stage: inflation,
          pressures: [2.79, 3.74, 4.83, 5.281, 5.963]}
      b: {alpha: 0.1, beta: 1, contact: adhesive, stage: inflation,
          pressures: [2.591, 2.887, 3.059, 3.238, 3.726]}
      c: {alpha: 0.1, beta: 1, contact: adhesive, stage: deflation, p_start: 3.477,
          pressures: [0.4, 1, 1.4, 2.8, 3.2]}
  fig11:
    paper_figure: 11
    caption: >-
      Energy release rate G (eq. 25) vs contact radius rho* for peeling on deflation, one curve per
      pressure, pull-off point q marked (beta = 1, k = 50, l = 0.5): (a) NH, alpha = 0, inflated
      adhesively to p = 4.1; (b) MR, alpha = 0.1, inflated adhesively to p = 4.7. The inflation
      pressures (not given in the paper) are the ones whose contact radius passes rho* = 0.6, so
      that every curve spans the printed rho* axis 0-0.6.
    panels:
      a: {alpha: 0, beta: 1, contact: adhesive, stage: peel, p_inflate: 4.1, n_extent: 40,
          pressures: [1.2, 1.4, 1.6, 2.2, 2.4]}
      b: {alpha: 0.1, beta: 1, contact: adhesive, stage: peel, p_inflate: 4.7, n_extent: 40,
          pressures: [1.2, 1.4, 1.6, 2.2, 2.4]}
  fig12:
    paper_figure: 12
    caption: >-
      Energy release rate G vs contact radius rho*, MR, alpha = 0.1, l = 0.5, pull-off point q
      marked: (a) stiffer substrate k = 100, beta = 1, inflated to p = 5.1; (b) pre-stretched
      membrane beta = 2, k = 50, inflated to p = 8.49 (the end of Fig. 4b). The inflation pressures
      are the ones whose contact radius passes rho* = 0.6. (b) is drawn on an axis that fits our
      data (G 0.57-3.9): the printed axis (G 0-0.4) and legend fit only beta = 1 (alpha = 0,
      beta = 1 repeats Fig. 11a); see the paper comparison.
    panels:
      a: {alpha: 0.1, beta: 1, k: 100, contact: adhesive, stage: peel, p_inflate: 5.1,
          n_extent: 40, pressures: [1.4, 1.6, 1.8, 2.3, 2.7]}
      b: {alpha: 0.1, beta: 2, contact: adhesive, stage: peel, p_inflate: 8.49, n_extent: 40,
          pressures: [1.2, 1.4, 1.6, 2.2, 2.4]}

# Parameter studies beyond the paper (membrane_contact.studies; every key documented in the
# schema). Built by `snakemake --cores 2 studies`, not by `all`: results/studies/<name>.nc/.pdf/.png.
studies:
  pulloff:
    description: >-
      Pull-off point (rho*_q, G_q) of peeling on deflation vs pre-stretch beta and substrate
      stiffness k (MR, alpha = 0.1, l = 0.5): inflated adhesively to 2 p_onset, deflated to
      0.7 p_onset. The paper: the pull-off point moves to larger rho* with pre-stretch, and a
      stiffer substrate needs a stronger adhesion to hold the contact.
    sweep:
      beta: {start: 1, stop: 3, num: 5}
      k: [10, 30, 100, 300, 1000, .inf]
    fixed: {alpha: 0.1, l: 0.5}
    quantities:
      - {name: onset}
      - {name: pulloff, relative_to: onset, p_inflate: 2.0, p: 0.7, n_extent: 16}
    chunk_size: 5
  indentation:
    description: >-
      Adhesive minus frictionless indentation t0 - l at a fixed pressure p = 6 over the material
      (alpha) and the pre-stretch (beta), k = 50, l = 0.5: the paper's Fig. 6 claim (adhesive
      contact indents more than frictionless), mapped.
    sweep:
      alpha: {start: 0, stop: 0.3, num: 7}
      beta: {start: 1, stop: 2, num: 6}
    fixed: {k: 50, l: 0.5}
    quantities:
      - {name: onset}
      - {name: indentation, p: 6}
    chunk_size: 6

# Fits of measured data (membrane_contact.fits; every key documented in the schema). Built by
# `snakemake --cores 2 fits`, not by `all`: results/fits/<name>.nc, .pdf/.png, _corner.pdf/.png,
# .md and results/fits/summary.md. Both data files are synthetic, made from the constants in
# their header (python -m membrane_contact.fits.synthetic NAME FILE SEED), so the fit shows
# the method recovering them.
fits:
  prestretched_stiff:
    description: >-
      Pre-stretched membrane (beta = 1.2) on a stiff substrate, frictionless: 30 inflation points
      made by collocation (independent of the shooting), four free constants, unknown noise.
    data: config/fits/prestretched_stiff.csv
    geometry: {Rf: 0.01, h: 1.0e-4, gap: 0.005}
    contact: frictionless
    parameters:
      C1: {min: 5.0e+4, max: 1.0e+6}
      alpha: {min: 0.0, max: 0.5}
      beta: {min: 1.0, max: 2.0}
      K: {min: 1.0e+6, max: 1.0e+10}
    noise: estimate
  adhesive_beta1:
    description: >-
      No pre-stretch, adhesive contact: inflation, deflation with the contact zone held and the
      detachment pressure give C1, alpha, K and the work of adhesion w (given sigmas).
    data: config/fits/adhesive_beta1.csv
    geometry: {Rf: 0.01, h: 1.0e-4, gap: 0.005}
    contact: adhesive
    parameters:
      C1: {min: 5.0e+4, max: 1.0e+6}
      alpha: {min: 0.0, max: 0.5}
      beta: 1.0
      K: {min: 1.0e+6, max: 1.0e+9}
      w: {min: 0.1, max: 20.0}
    noise: given
