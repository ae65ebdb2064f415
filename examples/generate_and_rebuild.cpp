// Makes a small car collection, then rebuilds one car with bigger wheels: the wheel housings
// follow their coupling. With a folder argument the collection is also written there.
#include <cstdio>

#include "cohandle/generate/generator.h"

int main(int argc, char** argv) {
  cohandle::GenerateOptions options;
  options.family = "cars";
  options.count = 5;
  options.seed = 1;
  const cohandle::Collection cars = cohandle::generate_collection(options);
  for (std::size_t i = 0; i < cars.shapes.size(); ++i) {
    const auto& p = cars.truth->models[i].parameters;
    std::printf("%s: %ld vertices, wheel radius %.3f m, housing radius %.3f m, spoiler %s\n", cars.shapes[i].id.c_str(),
                static_cast<long>(cars.shapes[i].mesh.V.rows()), p.at("wheel_radius"), p.at("housing_radius"),
                p.at("has_spoiler") > 0.5 ? "yes" : "no");
  }

  const auto& original = cars.truth->models[3].parameters;
  const auto edited =
      cohandle::rebuild_parameters("cars", original, {{"wheel_radius", 1.2 * original.at("wheel_radius")}});
  std::vector<int> face_surface;
  const cohandle::Mesh rebuilt = cohandle::build_model("cars", edited, options.density, &face_surface);
  std::printf("car-03 with 20%% bigger wheels: wheel radius %.3f m, housing radius %.3f m, %ld faces\n",
              edited.at("wheel_radius"), edited.at("housing_radius"), static_cast<long>(rebuilt.F.rows()));

  if (argc > 1) cohandle::write_generated_collection(cars, argv[1]);
  return 0;
}
