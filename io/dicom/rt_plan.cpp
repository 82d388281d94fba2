// RT Plan decoding: beams, beam-limiting devices and control points with inheritance.
#include "io/dicom/rt_plan.h"

#include <dcmtk/config/osconfig.h>  // must come first among DCMTK headers
#include <dcmtk/dcmdata/dctk.h>

#include <algorithm>
#include <cmath>
#include <map>

#include "core/error.h"
#include "io/dicom/dicom_item.h"

namespace vista {
namespace {

bool is_x_jaw(const std::string& t) {
  return t == "X" || t == "ASYMX";
}
bool is_y_jaw(const std::string& t) {
  return t == "Y" || t == "ASYMY";
}
bool is_mlc(const std::string& t) {
  return t == "MLCX" || t == "MLCY";
}

// Reads one control point over the values inherited from the one before it.
void read_control_point(const DicomItem& c, const LeafBank& leaves, bool first,
                        RtControlPoint* cp) {
  cp->index = int(c.required_number(DCM_ControlPointIndex));
  auto angle = [&](const DcmTagKey& tag, double* v) {
    if (const auto x = c.number(tag))
      *v = *x;
    else if (first)
      c.fail(tag, "missing in the first control point");
    if (!(*v >= -360.0 && *v <= 360.0)) c.fail(tag, "angle out of range");
  };
  angle(DCM_GantryAngle, &cp->gantry_deg);
  angle(DCM_BeamLimitingDeviceAngle, &cp->collimator_deg);
  angle(DCM_PatientSupportAngle, &cp->couch_deg);
  if (const auto r = c.string(DCM_GantryRotationDirection)) cp->gantry_rotation = *r;
  if (const auto iso = c.numbers(DCM_IsocenterPosition); !iso.empty()) {
    if (iso.size() != 3) c.fail(DCM_IsocenterPosition, "needs 3 values");
    cp->isocentre = {iso[0], iso[1], iso[2]};
  } else if (first) {
    c.fail(DCM_IsocenterPosition, "missing in the first control point");
  }
  if (const auto e = c.number(DCM_NominalBeamEnergy)) cp->energy_mv = *e;
  if (const auto w = c.number(DCM_CumulativeMetersetWeight)) cp->cumulative_meterset_weight = *w;
  for (const DicomItem& p : c.items(DCM_BeamLimitingDevicePositionSequence)) {
    const std::string type = p.required_string(DCM_RTBeamLimitingDeviceType);
    const std::vector<double> v = p.required_numbers(DCM_LeafJawPositions, 0);
    if (is_x_jaw(type) || is_y_jaw(type)) {
      if (v.size() != 2) p.fail(DCM_LeafJawPositions, "a jaw pair needs 2 values");
      if (v[0] > v[1] + 1e-6) p.fail(DCM_LeafJawPositions, "jaw 1 lies beyond jaw 2");
      if (is_x_jaw(type)) {
        cp->has_x_jaws = true;
        cp->x1_mm = v[0];
        cp->x2_mm = v[1];
      } else {
        cp->has_y_jaws = true;
        cp->y1_mm = v[0];
        cp->y2_mm = v[1];
      }
    } else if (is_mlc(type)) {
      if (leaves.pairs == 0)
        p.fail(DCM_RTBeamLimitingDeviceType,
               type + " positions for a beam whose BeamLimitingDeviceSequence has no MLC");
      if (v.size() != size_t(2 * leaves.pairs))
        p.fail(DCM_LeafJawPositions, "has " + std::to_string(v.size()) + " values; the MLC's " +
                                         std::to_string(leaves.pairs) + " pairs need " +
                                         std::to_string(2 * leaves.pairs));
      cp->mlc = leaves;
      for (int k = 0; k < leaves.pairs; ++k) {
        cp->mlc.bank_a_mm[size_t(k)] = v[size_t(k)];
        cp->mlc.bank_b_mm[size_t(k)] = v[size_t(k + leaves.pairs)];
        if (v[size_t(k)] > v[size_t(k + leaves.pairs)] + 1e-6)
          p.fail(DCM_LeafJawPositions, "leaf pair " + std::to_string(k + 1) + " overlaps");
      }
    } else {
      p.fail(DCM_RTBeamLimitingDeviceType, "'" + type + "' is not a known device");
    }
  }
  if (first && leaves.pairs > 0 && cp->mlc.pairs == 0)
    c.fail(DCM_BeamLimitingDevicePositionSequence,
           "the first control point gives no MLC positions");
}

}  // namespace

RtPlan read_rt_plan(const DicomFile& file) {
  const DicomItem d = file.dataset();
  d.require_modality("RTPLAN");
  RtPlan plan;
  plan.sop_instance_uid = d.required_string(DCM_SOPInstanceUID);
  plan.frame_of_reference_uid = d.string(DCM_FrameOfReferenceUID).value_or("");
  plan.label = d.string(DCM_RTPlanLabel).value_or("");
  plan.name = d.string(DCM_RTPlanName).value_or("");
  for (const DicomItem& r : d.items(DCM_ReferencedStructureSetSequence))
    if (auto uid = r.string(DCM_ReferencedSOPInstanceUID)) plan.referenced_structure_set_uid = *uid;

  std::map<int, std::string> positions;  // patient set-up number -> position
  for (const DicomItem& s : d.items(DCM_PatientSetupSequence))
    positions[int(s.number(DCM_PatientSetupNumber).value_or(0))] =
        s.string(DCM_PatientPosition).value_or("");
  std::map<int, double> meterset;  // beam number -> MU (first fraction group)
  for (const DicomItem& g : d.items(DCM_FractionGroupSequence)) {
    for (const DicomItem& rb : g.items(DCM_ReferencedBeamSequence))
      if (const auto n = rb.number(DCM_ReferencedBeamNumber))
        if (const auto mu = rb.number(DCM_BeamMeterset)) meterset.emplace(int(*n), *mu);
    break;
  }

  for (const DicomItem& b : d.required_items(DCM_BeamSequence)) {
    RtBeam beam;
    beam.number = int(b.required_number(DCM_BeamNumber));
    beam.name = b.string(DCM_BeamName).value_or("Beam " + std::to_string(beam.number));
    beam.description = b.string(DCM_BeamDescription).value_or("");
    beam.machine = b.string(DCM_TreatmentMachineName).value_or("");
    beam.beam_type = b.string(DCM_BeamType).value_or("");
    beam.radiation_type = b.string(DCM_RadiationType).value_or("");
    beam.sad_mm = b.number(DCM_SourceAxisDistance).value_or(1000.0);
    if (!(beam.sad_mm > 0.0)) b.fail(DCM_SourceAxisDistance, "must be > 0");
    beam.final_cumulative_meterset_weight =
        b.number(DCM_FinalCumulativeMetersetWeight).value_or(1.0);
    if (const auto it = meterset.find(beam.number); it != meterset.end())
      beam.meterset_mu = it->second;
    const int setup = int(b.number(DCM_ReferencedPatientSetupNumber).value_or(0));
    if (const auto it = positions.find(setup); it != positions.end())
      beam.patient_position = it->second;
    else if (positions.size() == 1)
      beam.patient_position = positions.begin()->second;

    LeafBank leaves;
    for (const DicomItem& dev : b.items(DCM_BeamLimitingDeviceSequence)) {
      const std::string type = dev.required_string(DCM_RTBeamLimitingDeviceType);
      beam.limiting_devices.push_back(type);
      if (!is_mlc(type)) continue;
      const int pairs = int(dev.required_number(DCM_NumberOfLeafJawPairs));
      if (pairs < 1 || pairs > kMaxLeafPairs)
        dev.fail(DCM_NumberOfLeafJawPairs, std::to_string(pairs) + " pairs; 1 to " +
                                               std::to_string(kMaxLeafPairs) + " are supported");
      const std::vector<double> bounds =
          dev.required_numbers(DCM_LeafPositionBoundaries, size_t(pairs + 1));
      for (int k = 0; k < pairs; ++k)
        if (!(bounds[size_t(k + 1)] > bounds[size_t(k)]))
          dev.fail(DCM_LeafPositionBoundaries, "boundaries must increase");
      leaves.pairs = pairs;
      leaves.moves_along_x = type == "MLCX";
      std::copy(bounds.begin(), bounds.end(), leaves.boundaries_mm.begin());
    }

    RtControlPoint cp;
    const std::vector<DicomItem> points = b.required_items(DCM_ControlPointSequence);
    for (size_t k = 0; k < points.size(); ++k) {
      read_control_point(points[k], leaves, k == 0, &cp);
      if (k == 0 && cp.energy_mv <= 0.0 && beam.radiation_type == "PHOTON")
        points[k].fail(DCM_NominalBeamEnergy, "missing in the first control point");
      beam.control_points.push_back(cp);
    }
    if (const auto n = b.number(DCM_NumberOfControlPoints); n && size_t(*n) != points.size())
      b.fail(DCM_NumberOfControlPoints, "says " + std::to_string(size_t(*n)) + " but " +
                                            std::to_string(points.size()) + " are given");
    plan.beams.push_back(std::move(beam));
  }
  return plan;
}

Beam beam_at(const RtBeam& rb, size_t k) {
  const std::string where = "beam " + std::to_string(rb.number) + " '" + rb.name + "'";
  if (k >= rb.control_points.size())
    throw InputError(where, "has no control point " + std::to_string(k));
  if (!rb.patient_position.empty() && rb.patient_position != "HFS")
    throw InputError(where, "patient position " + rb.patient_position +
                                ": only head-first supine (HFS) plans are placed so far");
  const RtControlPoint& cp = rb.control_points[k];
  Beam b;
  b.name = rb.name;
  b.isocentre = cp.isocentre;
  b.gantry_deg = cp.gantry_deg;
  b.collimator_deg = cp.collimator_deg;
  b.couch_deg = cp.couch_deg;
  b.sad_mm = rb.sad_mm;
  b.energy_mv = cp.energy_mv;
  b.weight = rb.meterset_mu.value_or(1.0);
  b.mlc = cp.mlc;
  // Without jaws on an axis the MLC's open leaves bound the field there.
  double mlc_lo = INFINITY, mlc_hi = -INFINITY, across_lo = INFINITY, across_hi = -INFINITY;
  for (int p = 0; p < cp.mlc.pairs; ++p) {
    if (!(cp.mlc.bank_b_mm[size_t(p)] > cp.mlc.bank_a_mm[size_t(p)])) continue;
    mlc_lo = std::min(mlc_lo, cp.mlc.bank_a_mm[size_t(p)]);
    mlc_hi = std::max(mlc_hi, cp.mlc.bank_b_mm[size_t(p)]);
    across_lo = std::min(across_lo, cp.mlc.boundaries_mm[size_t(p)]);
    across_hi = std::max(across_hi, cp.mlc.boundaries_mm[size_t(p + 1)]);
  }
  const bool mlc_open = mlc_lo < mlc_hi;
  auto axis = [&](bool has_jaws, double j1, double j2, bool along, double* o1, double* o2) {
    if (has_jaws) {
      *o1 = j1;
      *o2 = j2;
    } else if (mlc_open) {
      *o1 = along ? mlc_lo : across_lo;
      *o2 = along ? mlc_hi : across_hi;
    } else {
      throw InputError(where, "control point " + std::to_string(k) +
                                  " has neither jaws nor open MLC leaves on one axis");
    }
  };
  axis(cp.has_x_jaws, cp.x1_mm, cp.x2_mm, cp.mlc.moves_along_x, &b.x1_mm, &b.x2_mm);
  axis(cp.has_y_jaws, cp.y1_mm, cp.y2_mm, !cp.mlc.moves_along_x, &b.y1_mm, &b.y2_mm);
  return b;
}

}  // namespace vista
