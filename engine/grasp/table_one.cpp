#include "grasp/table_one.h"

#include "core/errors.h"

namespace grasp::grasping {

TableOneResult tableOne(int robot_type, const Extremes& e) {
    const Eigen::Vector3d lo = e.min, hi = e.max, av = e.ave();
    switch (robot_type) {
        case 1:  // (x_max, y_min, z_ave) (x_max, y_max, z_ave) T (x_max, y_ave, z_ave) W y_max - y_min
            return {{hi.x(), lo.y(), av.z()}, {hi.x(), hi.y(), av.z()}, {hi.x(), av.y(), av.z()}, hi.y() - lo.y()};
        case 2:  // (x_max, y_ave, z_min) (x_max, y_ave, z_max) T (x_max, y_ave, z_ave) W z_max - z_min
            return {{hi.x(), av.y(), lo.z()}, {hi.x(), av.y(), hi.z()}, {hi.x(), av.y(), av.z()}, hi.z() - lo.z()};
        case 3:  // (x_min, y_max, z_ave) (x_max, y_max, z_ave) T (x_ave, y_max, z_ave) W x_max - x_min
            // The paper prints T = (x_ave, y_max, z_max). Every other row puts T at the midpoint of
            // C1 and C2, and C1, C2 here lie at z_ave, so z_max is a misprint for z_ave.
            return {{lo.x(), hi.y(), av.z()}, {hi.x(), hi.y(), av.z()}, {av.x(), hi.y(), av.z()}, hi.x() - lo.x()};
        case 4:  // (x_ave, y_max, z_min) (x_ave, y_max, z_max) T (x_ave, y_max, z_ave) W z_max - z_min
            return {{av.x(), hi.y(), lo.z()}, {av.x(), hi.y(), hi.z()}, {av.x(), hi.y(), av.z()}, hi.z() - lo.z()};
        case 5:  // (x_ave, y_min, z_min) (x_ave, y_max, z_min) T (x_ave, y_ave, z_min) W y_max - y_min
            return {{av.x(), lo.y(), lo.z()}, {av.x(), hi.y(), lo.z()}, {av.x(), av.y(), lo.z()}, hi.y() - lo.y()};
        case 6:  // (x_min, y_ave, z_min) (x_max, y_ave, z_min) T (x_ave, y_ave, z_min) W x_max - x_min
            return {{lo.x(), av.y(), lo.z()}, {hi.x(), av.y(), lo.z()}, {av.x(), av.y(), lo.z()}, hi.x() - lo.x()};
        default: throw InputError("robot grasp type " + std::to_string(robot_type) + " is outside 1..6");
    }
}

}  // namespace grasp::grasping
