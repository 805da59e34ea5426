// A check of a ROS 1 bag's record framing before rosbag_storage reads it.
//
// Why: Debian's rosbag_storage (1.15) trusts the length fields of a bag. A
// field length past the end of its record header made ros::Header::parse copy
// beyond its buffer, and an index entry pointing inside a record made it read
// from anywhere (found by tests/fuzz/fuzz_bag.cc within minutes), so a
// damaged bag could crash reflo instead of failing with exit 2. This walks the
// framing only -- each record's header length, fields and data length, inside
// every chunk (decompressed with bz2 / roslz4 as rosbag_storage does) and
// connection record too -- and checks that every position rosbag_storage
// seeks to (index, chunks) is where a record starts, every message offset
// where a message record starts (only the file header's index_pos may be 0,
// an unindexed bag), and that an index data or chunk info record holds
// exactly the entries it counts (which is all rosbag_storage reads of it). It
// decodes no message; rosbag_storage still does all the reading.
#ifndef REFLO_SRC_ROSBAG_BAG_FRAMING_H_
#define REFLO_SRC_ROSBAG_BAG_FRAMING_H_

#include <string>

#include "reflo/common/status.h"

namespace reflo::rosbag_input::internal {

// Ok for a well-framed bag of format 2.0 (every ROS 1 release since 2010);
// kNotFound when it cannot be opened; kInvalidInput "byte N: ..." for a length
// that does not fit or a position where no record starts, and for any other
// first line (format 1.2 included).
Status CheckBagFraming(const std::string& path);

}  // namespace reflo::rosbag_input::internal

#endif  // REFLO_SRC_ROSBAG_BAG_FRAMING_H_
