#include "common_flags.h"
#include "localization_inputs.h"

#include <gflags/gflags.h>

#include "reflo/io/map_io.h"
#include "reflo/io/mount_io.h"

namespace reflo::cli {

Status LoadConfigFlag(Config* config) {
  if (FLAGS_config.empty()) return Status::Ok();
  StatusOr<Config> loaded = LoadConfig(FLAGS_config, *config);
  if (!loaded.ok()) return loaded.status();
  *config = std::move(loaded).value();
  return Status::Ok();
}

Status LoadMapsAndMount(LocalizationInputs* inputs) {
  StatusOr<ReflectorMap> map = ReadMap(FLAGS_map);
  if (!map.ok()) return map.status();
  inputs->map = std::move(*map);
  if (!FLAGS_init_map.empty()) {
    StatusOr<ReflectorMap> m = ReadMap(FLAGS_init_map);
    if (!m.ok()) return m.status();
    inputs->init_map = std::make_unique<ReflectorMap>(std::move(*m));
  }
  if (!FLAGS_mount.empty()) {
    StatusOr<Mount> m = ReadMount(FLAGS_mount);
    if (!m.ok()) return m.status();
    inputs->mount = *m;
  }
  return Status::Ok();
}

}  // namespace reflo::cli
