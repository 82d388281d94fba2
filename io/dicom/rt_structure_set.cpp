// RT Structure Set decoding: ROI names and numbers joined with their contours and colours.
#include "io/dicom/rt_structure_set.h"

#include <dcmtk/config/osconfig.h>  // must come first among DCMTK headers
#include <dcmtk/dcmdata/dctk.h>

#include <map>

#include "core/error.h"
#include "io/dicom/dicom_item.h"

namespace vista {

RtStructureSet read_rt_structure_set(const DicomFile& file) {
  const DicomItem d = file.dataset();
  d.require_modality("RTSTRUCT");
  RtStructureSet out;
  out.sop_instance_uid = d.required_string(DCM_SOPInstanceUID);
  out.label = d.string(DCM_StructureSetLabel).value_or("");
  for (const DicomItem& f : d.items(DCM_ReferencedFrameOfReferenceSequence)) {
    if (out.frame_of_reference_uid.empty())
      out.frame_of_reference_uid = f.string(DCM_FrameOfReferenceUID).value_or("");
    for (const DicomItem& st : f.items(DCM_RTReferencedStudySequence))
      for (const DicomItem& se : st.items(DCM_RTReferencedSeriesSequence))
        if (out.referenced_series_uid.empty())
          out.referenced_series_uid = se.string(DCM_SeriesInstanceUID).value_or("");
  }

  std::map<int, size_t> by_number;
  for (const DicomItem& r : d.required_items(DCM_StructureSetROISequence)) {
    Roi roi;
    roi.number = int(r.required_number(DCM_ROINumber));
    roi.name = r.string(DCM_ROIName).value_or("ROI " + std::to_string(roi.number));
    roi.frame_of_reference_uid =
        r.string(DCM_ReferencedFrameOfReferenceUID).value_or(out.frame_of_reference_uid);
    if (by_number.count(roi.number))
      r.fail(DCM_ROINumber, std::to_string(roi.number) + " is used by two ROIs");
    by_number[roi.number] = out.rois.size();
    out.rois.push_back(std::move(roi));
  }
  if (out.frame_of_reference_uid.empty() && !out.rois.empty())
    out.frame_of_reference_uid = out.rois.front().frame_of_reference_uid;

  for (const DicomItem& rc : d.items(DCM_ROIContourSequence)) {
    const int number = int(rc.required_number(DCM_ReferencedROINumber));
    const auto it = by_number.find(number);
    if (it == by_number.end())
      rc.fail(DCM_ReferencedROINumber,
              std::to_string(number) + " names no ROI of the StructureSetROISequence");
    Roi& roi = out.rois[it->second];
    const std::vector<double> c = rc.numbers(DCM_ROIDisplayColor);
    if (c.size() == 3) {
      roi.color = glm::vec3(float(c[0]), float(c[1]), float(c[2])) / 255.0f;
      roi.has_color = true;
    }
    for (const DicomItem& ci : rc.items(DCM_ContourSequence)) {
      RoiContour contour;
      contour.where = ci.where();
      const std::string type = ci.required_string(DCM_ContourGeometricType);
      if (type == "CLOSED_PLANAR")
        contour.type = RoiContour::Type::closed_planar;
      else if (type == "OPEN_PLANAR")
        contour.type = RoiContour::Type::open_planar;
      else if (type == "OPEN_NONPLANAR")
        contour.type = RoiContour::Type::open_nonplanar;
      else if (type == "POINT")
        contour.type = RoiContour::Type::point;
      else
        ci.fail(DCM_ContourGeometricType, "'" + type + "' is not a contour type");
      const std::vector<double> xyz = ci.required_numbers(DCM_ContourData, 0);
      if (xyz.size() % 3 != 0)
        ci.fail(DCM_ContourData, std::to_string(xyz.size()) + " values are not x/y/z triples");
      if (const auto n = ci.number(DCM_NumberOfContourPoints); n && size_t(*n) != xyz.size() / 3)
        ci.fail(DCM_NumberOfContourPoints, "says " + std::to_string(size_t(*n)) +
                                               " points but ContourData has " +
                                               std::to_string(xyz.size() / 3));
      contour.points.reserve(xyz.size() / 3);
      for (size_t k = 0; k < xyz.size(); k += 3)
        contour.points.emplace_back(xyz[k], xyz[k + 1], xyz[k + 2]);
      roi.contours.push_back(std::move(contour));
    }
  }
  for (const DicomItem& o : d.items(DCM_RTROIObservationsSequence)) {
    const auto number = o.number(DCM_ReferencedROINumber);
    if (!number) continue;
    const auto it = by_number.find(int(*number));
    if (it != by_number.end())
      out.rois[it->second].interpreted_type = o.string(DCM_RTROIInterpretedType).value_or("");
  }
  return out;
}

}  // namespace vista
