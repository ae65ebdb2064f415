#pragma once
// FamilyDefinition: everything the generator knows about one family, and the registry.
#include <functional>
#include <map>
#include <string>
#include <vector>

#include "cohandle/generate/generator.h"
#include "mesh_assembler.h"

namespace cohandle::generate_internal {

/// Read access to a full parameter set; a missing name is an InputError.
class ParameterReader {
 public:
  ParameterReader(const std::string& family, const std::map<std::string, double>& values)
      : family_(family), values_(values) {}
  double operator[](const std::string& name) const;
  bool flag(const std::string& name) const { return (*this)[name] >= 0.5; }
  int count(const std::string& name) const;

 private:
  const std::string& family_;
  const std::map<std::string, double>& values_;
};

struct FamilyDefinition {
  FamilyInfo info;
  std::string singular;                    ///< shape id prefix, e.g. "car"
  std::vector<std::string> surface_names;  ///< the fixed surface table, "<part>:<tag>"
  /// Adds the model's parts to `mesh`, in family units. Called with a complete parameter set.
  std::function<void(const ParameterReader& p, double density, MeshAssembler& mesh)> build;
};

/// Appends "<part>:<tag>" for every tag.
void add_surfaces(std::vector<std::string>& table, const std::string& part, const std::vector<std::string>& tags);

/// Parameter and coupling shorthands used by the family tables.
FamilyParameter length_parameter(std::string name, double mean, double std, double min, double max, std::string doc,
                                 std::string unit = "m");
FamilyParameter flag_parameter(std::string name, double probability, std::string doc);
FamilyParameter count_parameter(std::string name, double mean, double std, double min, double max, std::string doc);
/// A dependent parameter: its distribution comes from `coupling`; mean/std are the implied ones
/// (given the source's), [min, max] still clamps.
FamilyParameter coupled_parameter(std::string name, double min, double max, std::string doc, std::string unit = "m");

/// A witness on every "<part>:<tag>" of `parts` x `tags`.
ParameterWitness witness(std::string parameter, const std::vector<std::string>& parts,
                         const std::vector<std::string>& tags, std::vector<Dof> dofs, std::string doc);

/// Fills the implied mean and std of the coupled parameters and checks the tables (every coupling's
/// source is declared before its dependent, one coupling per dependent; every witness names a
/// declared parameter, surfaces of the table and at least one DOF; every coupled parameter has a
/// witness); throws std::logic_error.
FamilyDefinition complete_family(FamilyDefinition family);

const FamilyDefinition& car_family();
const FamilyDefinition& airplane_family();
const FamilyDefinition& scooter_family();
const FamilyDefinition& bicycle_family();

/// The family named `family` (as in FamilyInfo::name). Throws InputError listing the known ones.
const FamilyDefinition& family_definition(const std::string& family);

}  // namespace cohandle::generate_internal
