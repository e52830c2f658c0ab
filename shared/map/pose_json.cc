#include "shared/map/pose_json.h"

namespace bimodal {

nlohmann::json PoseJson(const Rigid3d& cam_from_map) {
  const Eigen::Vector3d center = CameraCenterInWorld(cam_from_map);
  return {{"cam_from_map",
           {{"qw", cam_from_map.rotation.w()},
            {"qx", cam_from_map.rotation.x()},
            {"qy", cam_from_map.rotation.y()},
            {"qz", cam_from_map.rotation.z()},
            {"tx", cam_from_map.translation.x()},
            {"ty", cam_from_map.translation.y()},
            {"tz", cam_from_map.translation.z()}}},
          {"position_in_map", {center.x(), center.y(), center.z()}}};
}

}  // namespace bimodal
