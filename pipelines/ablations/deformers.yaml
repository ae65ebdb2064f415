# Ablation: the deformers on the same edit plans — fem with YK14's vulnerability material, fem
# with a homogeneous material (YK14 Fig. 12's comparison), ARAP and the influence blend: time per
# edit, handle residual, volume change, salient distortion, and the deformed models side by side.
#   cohandle sweep pipelines/ablations/deformers.yaml --jobs 2
#   cohandle report runs/deformers
version: 1
name: deformers
pipeline: deformers.pipeline.yaml
points:
  - { stages.deform: { plugin: fem } }
  - { stages.deform: { plugin: fem, params: { material: homogeneous } } }
  - { stages.deform: { plugin: arap } }
  - { stages.deform: { plugin: influence } }
