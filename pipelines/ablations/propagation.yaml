# Ablation: the four propagators (YK14 Eq. 4 / Eq. 6 by SQP, by Ceres, by the LP of GLPK, and
# He & Sun's ADMM) on the same six tasks of one learned model: per-edit time, objective and the
# soft constraints left violated.
#   cohandle sweep pipelines/ablations/propagation.yaml --jobs 2
#   cohandle report runs/propagation
version: 1
name: propagation
pipeline: propagation.pipeline.yaml
grid:
  stages.propagate.plugin: [sqp, ceres, lp, he-sun]
