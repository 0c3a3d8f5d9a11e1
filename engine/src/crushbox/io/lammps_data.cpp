#include "crushbox/io/lammps_data.hpp"

#include <fstream>
#include <sstream>
#include <stdexcept>

namespace crushbox {

LammpsData read_lammps_data(const std::string& path) {
  std::ifstream in(path);
  if (!in) throw std::runtime_error(path + ": cannot open LAMMPS data file");
  LammpsData d;
  d.lo.setZero();
  d.hi.setZero();
  long natoms = -1;
  std::string line;
  int lineno = 0;
  bool in_atoms = false;
  auto fail = [&](const std::string& what) {
    throw std::runtime_error(path + ":" + std::to_string(lineno) + ": " + what);
  };
  while (std::getline(in, line)) {
    ++lineno;
    const auto hash = line.find('#');
    const std::string body = line.substr(0, hash);
    std::istringstream ss(body);
    std::string w1, w2, w3, w4;
    if (!in_atoms) {
      double a, b;
      if (body.find("atoms") != std::string::npos && (ss >> natoms) && natoms >= 0) continue;
      ss.clear(); ss.str(body);
      if ((ss >> a >> b >> w1 >> w2)) {
        if (w1 == "xlo" && w2 == "xhi") { d.lo.x() = a; d.hi.x() = b; continue; }
        if (w1 == "ylo" && w2 == "yhi") { d.lo.y() = a; d.hi.y() = b; continue; }
        if (w1 == "zlo" && w2 == "zhi") { d.lo.z() = a; d.hi.z() = b; continue; }
      }
      ss.clear(); ss.str(body);
      if ((ss >> w1) && w1 == "Atoms") {
        if (line.find("sphere") == std::string::npos && hash != std::string::npos)
          fail("Atoms section is not atom_style sphere");
        in_atoms = true;
        if (natoms < 0) fail("Atoms section before the atom count");
        d.atoms.reserve(natoms);
      }
      continue;
    }
    // in the Atoms section
    ss.clear(); ss.str(body);
    LammpsSphere s;
    long type;
    if (!(ss >> s.id)) {
      if (!d.atoms.empty() && static_cast<long>(d.atoms.size()) >= natoms) break;  // next section
      continue;  // blank line
    }
    if (!(ss >> type >> s.diameter >> s.density >> s.x.x() >> s.x.y() >> s.x.z()))
      fail("expected 'id type diameter density x y z'");
    long ix = 0, iy = 0, iz = 0;
    if (ss >> ix >> iy >> iz) {
      // image flags are ignored: positions are inside the box and periodic
    }
    d.atoms.push_back(s);
    if (static_cast<long>(d.atoms.size()) == natoms) break;
  }
  if (natoms < 0) throw std::runtime_error(path + ": no 'atoms' count line");
  if (static_cast<long>(d.atoms.size()) != natoms)
    throw std::runtime_error(path + ": expected " + std::to_string(natoms) + " atoms, read " +
                             std::to_string(d.atoms.size()));
  if (!((d.hi - d.lo).minCoeff() > 0.0)) throw std::runtime_error(path + ": missing or empty box bounds");
  return d;
}

}  // namespace crushbox
