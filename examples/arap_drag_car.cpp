// Drags the front of a generated car up in five steps with one ArapSolver: the factorisation is
// done once, every step is a solve warm-started from the previous one. The rear stays; parts that
// touch neither end (wheels, for instance) keep their rest pose.
#include <cstdio>

#include "cohandle/generate/generator.h"
#include "cohandle/geometry/arap.h"

int main() {
  std::vector<int> face_surface;
  const cohandle::Mesh car =
      cohandle::build_model("cars", cohandle::sample_parameters("cars", 1, 0), 1.0, &face_surface);
  const double front = car.V.col(0).maxCoeff(), rear = car.V.col(0).minCoeff();
  const double length = front - rear;
  std::vector<int> fixed;
  for (Eigen::Index v = 0; v < car.V.rows(); ++v) {
    const double t = (car.V(v, 0) - rear) / length;
    if (t < 0.1 || t > 0.9) fixed.push_back(static_cast<int>(v));
  }
  cohandle::ArapOptions options;
  options.max_iterations = 300;
  options.tolerance = 1e-5;
  cohandle::ArapSolver solver(car, fixed, options);
  std::printf("%ld vertices, %zu fixed, %d free in %d of %d parts\n", static_cast<long>(car.V.rows()), fixed.size(),
              solver.free_vertex_count(), solver.constrained_part_count(), solver.part_count());

  cohandle::ArapSolver::Result previous;
  for (int step = 1; step <= 5; ++step) {
    cohandle::MatrixX3d targets(static_cast<Eigen::Index>(fixed.size()), 3);
    for (std::size_t k = 0; k < fixed.size(); ++k) {
      targets.row(static_cast<Eigen::Index>(k)) = car.V.row(fixed[k]);
      if (car.V(fixed[k], 0) > rear + 0.5 * length) targets(static_cast<Eigen::Index>(k), 1) += 0.01 * length * step;
    }
    const cohandle::ArapSolver::Result r = solver.solve(targets, step > 1 ? &previous.V : nullptr);
    std::printf("step %d: front lifted %.3f m, %d iterations, energy %.3g, %s\n", step, 0.01 * length * step,
                r.iterations, r.energy, r.converged ? "converged" : "not converged");
    if (!r.V.allFinite()) return 1;
    previous = r;
  }
  return 0;
}
