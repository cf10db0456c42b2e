#include "stabilizers/ann/dataset_csv.h"

#include "formats/csv_table.h"

#include <algorithm>
#include <cctype>
#include <cmath>
#include <cstdio>
#include <fstream>
#include <sstream>
#include <vector>

namespace stabnet::stabilizers::ann {

namespace {

// The header's names and the cells as every CSV reader of ours reads them
// (formats/csv_table.h: the validation traces read the same exports).
using formats::normaliseColumnName;
using formats::splitCsvLine;

int findColumn(const std::vector<std::string>& names, std::initializer_list<const char*> aliases) {
    for (std::size_t i = 0; i < names.size(); ++i)
        for (const char* a : aliases)
            if (names[i] == a) return static_cast<int>(i);
    return -1;
}

}  // namespace

Dataset readDatasetCsv(const std::string& path) {
    std::ifstream in(path);
    if (!in) throw DatasetError(path + ": cannot open");
    return parseDatasetCsv(in, path);
}

Dataset parseDatasetCsv(std::istream& in, const std::string& path) {
    std::string line;
    int lineNo = 0;
    auto fail = [&](const std::string& why) { throw DatasetError(path + ":" + std::to_string(lineNo) + ": " + why); };
    // Header.
    while (std::getline(in, line)) {
        ++lineNo;
        if (!line.empty() && line.back() == '\r') line.pop_back();
        if (line.empty() || line[0] == '#') continue;
        break;
    }
    if (line.empty() || line[0] == '#') throw DatasetError(path + ": no header row (expected columns time, upss, omega)");
    const char sep = line.find('\t') != std::string::npos ? '\t' : line.find(';') != std::string::npos ? ';' : ',';
    std::vector<std::string> names;
    for (const auto& c : splitCsvLine(line, sep)) names.push_back(normaliseColumnName(c));
    const int cT = findColumn(names, {"time", "time_s", "t"});
    const int cU = findColumn(names, {"upss", "upss_pu", "vs", "u"});
    const int cW = findColumn(names, {"omega", "omega_pu", "speed", "speed_pu", "w"});
    if (cT < 0) fail("no time column (time, time_s or t) in the header");
    if (cU < 0) fail("no UPSS column (upss, upss_pu, vs or u) in the header");
    if (cW < 0) fail("no speed column (omega, omega_pu, speed, speed_pu or w) in the header");
    // Optional: the electrical power and the terminal voltage (identifiers with those channels).
    const int cP = findColumn(names, {"pe", "pe_pu", "p", "power"});
    const int cV = findColumn(names, {"vt", "vt_pu", "voltage"});
    const std::string colName[5] = {"time", "upss", "omega", "pe", "vt"};
    const int cols[5] = {cT, cU, cW, cP, cV};

    Dataset d;
    while (std::getline(in, line)) {
        ++lineNo;
        if (!line.empty() && line.back() == '\r') line.pop_back();
        if (line.empty() || line[0] == '#') continue;
        const auto cells = splitCsvLine(line, sep);
        double v[5] = {0, 0, 0, 0, 0};
        for (int c = 0; c < 5; ++c) {
            if (cols[c] < 0) continue;
            if (cols[c] >= static_cast<int>(cells.size())) fail("column '" + colName[c] + "' is missing on this row");
            const std::string& cell = cells[static_cast<std::size_t>(cols[c])];
            char* end = nullptr;
            v[c] = std::strtod(cell.c_str(), &end);
            while (end && *end && std::isspace(static_cast<unsigned char>(*end))) ++end;
            if (cell.empty() || end == cell.c_str() || (end && *end)) fail("column '" + colName[c] + "': '" + cell + "' is not a number");
            if (!std::isfinite(v[c])) fail("column '" + colName[c] + "': " + cell + " is not finite");
        }
        if (!d.timeS.empty() && !(v[0] > d.timeS.back())) fail("time " + cells[static_cast<std::size_t>(cT)] + " does not increase");
        if (d.timeS.size() >= 2) {
            const double h = d.timeS[1] - d.timeS[0];
            if (std::abs((v[0] - d.timeS.back()) - h) > 1e-6 * h)
                fail("time step " + std::to_string(v[0] - d.timeS.back()) + " s differs from the first step " +
                     std::to_string(h) + " s (uniform sampling required; resample first)");
        }
        d.timeS.push_back(v[0]);
        d.upssPu.push_back(v[1]);
        d.omegaPu.push_back(v[2]);
        if (cP >= 0) d.pePu.push_back(v[3]);
        if (cV >= 0) d.vtPu.push_back(v[4]);
    }
    if (d.size() < 10) throw DatasetError(path + ": only " + std::to_string(d.size()) + " data rows (at least 10 needed)");
    d.sampleTimeS = (d.timeS.back() - d.timeS.front()) / static_cast<double>(d.size() - 1);
    return d;
}

void writeDatasetCsv(const std::string& path, const Dataset& d) {
    std::FILE* f = std::fopen(path.c_str(), "w");
    if (!f) throw DatasetError(path + ": cannot write");
    const bool pe = d.pePu.size() == d.size(), vt = d.vtPu.size() == d.size();
    std::fprintf(f, "time_s,upss_pu,omega_pu%s%s\n", pe ? ",pe_pu" : "", vt ? ",vt_pu" : "");
    for (std::size_t k = 0; k < d.size(); ++k) {
        std::fprintf(f, "%.17g,%.17g,%.17g", d.timeS[k], d.upssPu[k], d.omegaPu[k]);
        if (pe) std::fprintf(f, ",%.17g", d.pePu[k]);
        if (vt) std::fprintf(f, ",%.17g", d.vtPu[k]);
        std::fputc('\n', f);
    }
    if (std::fclose(f) != 0) throw DatasetError(path + ": write failed");
}

}  // namespace stabnet::stabilizers::ann
