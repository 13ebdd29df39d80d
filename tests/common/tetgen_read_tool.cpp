// TetGen's own file readers on a surface arbormesh wrote: tetgenio::load_plc picks the reader
// by the extension (.off, .ply, .stl: ASCII only), then TetGen tetrahedralizes what it read as a PLC.
// Prints "points N", "facets N" and "tetrahedra N"; exit 0 when it read and meshed, 2 when not.
// An independent reader for tests/volume/surface_formats.py.

#include <tetgen.h>

#include <cstdio>
#include <string>
#include <vector>

int main(int argc, char** argv) {
  if (argc != 2) {
    std::fprintf(stderr, "usage: %s SURFACE.{off,ply,stl}\n", argv[0]);
    return 2;
  }
  std::string path = argv[1];
  const std::size_t dot = path.rfind('.');
  if (dot == std::string::npos) {
    std::printf("%s: no extension for TetGen to pick a reader by\n", argv[1]);
    return 2;
  }
  // load_plc takes the name without the extension and the object type from it.
  const std::string ext = path.substr(dot + 1);
  const int type = ext == "off" ? tetgenbehavior::OFF : ext == "ply" ? tetgenbehavior::PLY
                 : ext == "stl" ? tetgenbehavior::STL : -1;
  if (type < 0) {
    std::printf("%s: TetGen has no reader for .%s\n", argv[1], ext.c_str());
    return 2;
  }
  std::vector<char> stem(path.begin(), path.begin() + static_cast<std::ptrdiff_t>(dot));
  stem.push_back('\0');
  tetgenio in, out;
  try {
    if (!in.load_plc(stem.data(), type)) {
      std::printf("%s: TetGen's reader refused it\n", argv[1]);
      return 2;
    }
    std::printf("points %d\nfacets %d\n", in.numberofpoints, in.numberoffacets);
    std::fflush(stdout);
    char switches[] = "pQ";
    tetrahedralize(switches, &in, &out);
  } catch (...) {
    std::printf("%s: TetGen threw\n", argv[1]);
    return 2;
  }
  std::printf("tetrahedra %d\n", out.numberoftetrahedra);
  return out.numberoftetrahedra > 0 ? 0 : 2;
}
