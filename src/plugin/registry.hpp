// The testbed's plug-in registry (plugin.hpp): the named controller and estimator factories of
// the in-tree plug-ins (src/plugins/*, registered on first use), of the shared libraries loaded
// by name (`controller.plugin`) and of the Python module's controllers. One per process.
#pragma once

#include <map>
#include <mutex>
#include <set>
#include <string>
#include <vector>

#include "plugin/plugin.hpp"

namespace ibvs::plugin {

class Registry final : public Registrar {
 public:
  /// The process's registry, with the in-tree plug-ins registered.
  static Registry& Global();

  /// A second factory under a name already taken is an error (PluginError naming both origins).
  void AddController(const std::string& name, ControllerFactory factory) override;
  void AddEstimator(const std::string& name, EstimatorFactory factory) override;
  /// The factory registered under `name`, or an empty one.
  ControllerFactory Controller(const std::string& name) const;
  EstimatorFactory Estimator(const std::string& name) const;
  std::vector<std::string> ControllerNames() const;
  std::vector<std::string> EstimatorNames() const;

  /// Loads a plug-in library (once per file) and registers what it provides. Throws PluginError
  /// naming the file when it is missing, cannot be loaded, lacks the entry points or was built
  /// for another kAbiVersion.
  void LoadLibrary(const std::string& path);

 private:
  Registry() = default;
  template <class F>
  void Add(std::map<std::string, std::pair<F, std::string>>& table, const std::string& kind,
           const std::string& name, F factory);

  mutable std::recursive_mutex mutex_;
  std::string origin_ = "built in";  ///< who is registering now (a library's path)
  std::map<std::string, std::pair<ControllerFactory, std::string>> controllers_;
  std::map<std::string, std::pair<EstimatorFactory, std::string>> estimators_;
  std::set<std::string> loaded_;
};

/// Builds a controller through the registry and checks its params block: a key the factory
/// did not read is a PluginError naming it and the keys it did read.
std::unique_ptr<OuterLoopController> MakeController(const std::string& name,
                                                    const ControllerContext& context);
std::unique_ptr<VelocityEstimator> MakeEstimator(const std::string& name,
                                                 const EstimatorContext& context);

}  // namespace ibvs::plugin
