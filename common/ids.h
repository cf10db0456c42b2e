// Ids that travel as bounded strings (the IDL's string<64>): one way to make
// them fit.
#pragma once

#include <functional>
#include <string>

namespace stabnet {

// An id of at most maxSize characters (maxSize >= 13): a longer one is cut
// and ends with "~" and a hash of the whole (up to 12 characters together),
// so that ids which differ only at the end stay apart. "~", not "#": run
// names become file names (traces/NAME.csv) that the report links to.
inline std::string boundedId(const std::string& id, std::size_t maxSize) {
    if (id.size() <= maxSize) return id;
    return id.substr(0, maxSize - 12) + "~" + std::to_string(std::hash<std::string>{}(id) % 100000000000ull);
}

}  // namespace stabnet
