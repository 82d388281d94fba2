// DICOM RT Structure Set: each ROI's name, colour and planar contours in patient space.
#pragma once

#include <glm/glm.hpp>
#include <string>
#include <vector>

namespace vista {

class DicomFile;

struct RoiContour {
  enum class Type { closed_planar, open_planar, open_nonplanar, point } type = Type::closed_planar;
  std::vector<glm::dvec3> points;  // patient LPS, mm
  std::string where;               // "rtss.dcm: ROIContourSequence[2] > ContourSequence[5]"
};

struct Roi {
  int number = 0;
  std::string name;
  std::string interpreted_type;  // RTROIInterpretedType (ORGAN, PTV, EXTERNAL, ...), if given
  glm::vec3 color{1.0f, 1.0f, 1.0f};
  bool has_color = false;
  std::string frame_of_reference_uid;
  std::vector<RoiContour> contours;
};

struct RtStructureSet {
  std::string sop_instance_uid, frame_of_reference_uid, label;
  std::string referenced_series_uid;  // the image series the contours were drawn on
  std::vector<Roi> rois;              // in StructureSetROISequence order
  std::vector<std::string> notes;
};

// Reads every ROI and contour; InputError names the file, sequence item and attribute.
// ROIs without contours are kept (they have a name and may be drawn elsewhere).
RtStructureSet read_rt_structure_set(const DicomFile& file);

}  // namespace vista
