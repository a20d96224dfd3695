// The record structure of a ROS1 bag (format 2.0), checked before rosbag reads it: rosbag and
// roscpp's header parser trust the lengths in the file, and a bag cut short or damaged makes them
// read past their buffers (found by fuzzing). Checked here: every record's header and data length
// fits the file, every header field fits its header and has a name, the file header's index
// position and every chunk position named in the index land on a record, and the records inside
// uncompressed chunks are whole too. Compressed chunks' insides are left to rosbag.
#pragma once

#include <filesystem>

namespace grasp::capture {

/// Throws InputError naming the file and the byte offset of the first fault.
void checkBagStructure(const std::filesystem::path& file);

}  // namespace grasp::capture
