# YK14's analysis (§4.1-4.4) on 19 generated cars: given part labels, primitive abstraction,
# seed clusters, constrained mean-shift, then the learned handle model. Segments made of several
# substantial closed pieces (the car body: lower body and cabin) get a primitive per piece.
version: 1
name: yk14-cars
seed: 1
collection: { generate: cars, count: 19, seed: 1 }
stages:
  segment:  { plugin: given-labels }
  abstract: { plugin: primitive-fit, params: { coverage: 0.9, split_components: true } }
  seeds:    { distance_factor: 0.1 }
  cluster:  { plugin: constrained-mean-shift }
  learn:    { translation_std: 0.05, rotation_std_deg: 10, scale_std: 0.05, family_threshold: 0.9 }
output: { segments: false }
