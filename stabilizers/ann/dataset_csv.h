// Identification records as CSV: what `stabnet identify` writes and what a
// commercial grid simulator exports (the study's offline workflow).
//
// A header row names the columns; recognised (case-insensitive, a unit in
// brackets ignored, e.g. "Speed [pu]"):
//   time:  time, time_s, t
//   UPSS:  upss, upss_pu, vs, u
//   speed: omega, omega_pu, speed, speed_pu, w
//   optional: pe, pe_pu (electrical power), vt, vt_pu (terminal voltage)
// Other columns are ignored. Separator ',', ';' or tab, taken from the
// header. Lines starting with '#' are comments. Time must increase in
// uniform steps (within 1e-6 of a step): the networks are discrete-time.
#pragma once

#include <istream>
#include <string>

#include "stabilizers/ann/narx_identifier.h"

namespace stabnet::stabilizers::ann {

class DatasetError : public std::runtime_error {
public:
    using std::runtime_error::runtime_error;
};

Dataset readDatasetCsv(const std::string& path);  // throws DatasetError naming path:line and the column
// The same from a stream; `name` stands for the file in the errors.
Dataset parseDatasetCsv(std::istream& in, const std::string& name);
void writeDatasetCsv(const std::string& path, const Dataset& d);

}  // namespace stabnet::stabilizers::ann
