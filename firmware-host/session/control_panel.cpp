// The panel's widgets: each edit becomes a set-value command, so panel, joystick and keys all
// change the state through the control thread alone.
#include "firmware-host/session/control_panel.h"

#include <imgui.h>

#include <cstdio>

namespace vista {
namespace {

// A slider on a target: sends the new value when the user moves it.
void slider(const char* label, SteerTarget t, const SteeringState& s, float lo, float hi,
            const char* format, const std::function<void(const ControlCommand&)>& send) {
  float v = float(steer_value(s, t));
  if (ImGui::SliderFloat(label, &v, lo, hi, format))
    send({ControlCommand::Kind::set, t, SteerAction::none, double(v)});
}

}  // namespace

void draw_control_panel(const PanelView& v, const std::function<void(const ControlCommand&)>& send,
                        const std::function<void(int)>& set_spacing) {
  const SteeringState& s = *v.steering;
  ImGui::SetNextWindowPos(ImVec2(8, 8), ImGuiCond_FirstUseEver);
  ImGui::SetNextWindowSize(ImVec2(300, 0), ImGuiCond_FirstUseEver);
  ImGui::SetNextWindowBgAlpha(0.8f);
  if (!ImGui::Begin("Vista controls")) {
    ImGui::End();
    return;
  }
  ImGui::Text("%.1f fps, ray spacing %d", v.fps, v.frame ? v.frame->spacing : 0);
  ImGui::TextUnformatted(v.link.c_str());
  ImGui::TextUnformatted(v.devices.c_str());
  if (ImGui::CollapsingHeader("Beams", ImGuiTreeNodeFlags_DefaultOpen)) {
    for (int b = 0; b < s.beam_count; ++b) {
      char label[96];
      const std::string& name = b < int(v.beam_names->size()) ? (*v.beam_names)[size_t(b)] : "";
      std::snprintf(label, sizeof label, "%d %s  %.0f deg", b + 1, name.c_str(),
                    s.beams[size_t(b)].gantry_deg);
      if (ImGui::RadioButton(label, s.selected_beam == b))
        send({ControlCommand::Kind::select_beam, SteerTarget::none, SteerAction::none, double(b)});
    }
    if (s.beam_count > 0) {
      slider("gantry", SteerTarget::beam_gantry, s, 0, 359.9f, "%.1f deg", send);
      slider("collimator", SteerTarget::beam_collimator, s, 0, 359.9f, "%.1f deg", send);
      slider("field x", SteerTarget::beam_field_x, s, 10, 400, "%.0f mm", send);
      slider("field y", SteerTarget::beam_field_y, s, 10, 400, "%.0f mm", send);
      const Beam& b = s.beams[size_t(s.selected_beam)];
      slider("isocentre x", SteerTarget::beam_iso_x, s, float(b.isocentre.x - 50),
             float(b.isocentre.x + 50), "%.1f mm", send);
      slider("isocentre y", SteerTarget::beam_iso_y, s, float(b.isocentre.y - 50),
             float(b.isocentre.y + 50), "%.1f mm", send);
      slider("isocentre z", SteerTarget::beam_iso_z, s, float(b.isocentre.z - 50),
             float(b.isocentre.z + 50), "%.1f mm", send);
      slider("weight", SteerTarget::beam_weight, s, 0, float(std::max(2 * b.weight, 1.0)), "%.1f",
             send);
    }
  }
  if (ImGui::CollapsingHeader("Dose levels", ImGuiTreeNodeFlags_DefaultOpen)) {
    slider("isovalues x", SteerTarget::dose_isovalue, s, 0.05f, 4.0f, "%.2f", send);
    slider("contours x", SteerTarget::contour_scale, s, 0.05f, 4.0f, "%.2f", send);
  }
  if (ImGui::CollapsingHeader("Cut plane", ImGuiTreeNodeFlags_DefaultOpen)) {
    bool visible = s.cut_plane_visible;
    if (ImGui::Checkbox("shown", &visible))
      send({ControlCommand::Kind::action, SteerTarget::none, SteerAction::toggle_cut_plane, 0});
    slider("offset", SteerTarget::cut_plane_offset, s, -150, 150, "%.0f mm", send);
  }
  if (ImGui::CollapsingHeader("View", ImGuiTreeNodeFlags_DefaultOpen)) {
    static const char* modes[] = {"isosurfaces", "DVR", "shaded DVR", "MIP"};
    int mode = int(s.mode);
    if (ImGui::Combo("mode", &mode, modes, 4))
      for (int k = int(s.mode); k != mode; k = (k + 1) % 4)
        send({ControlCommand::Kind::action, SteerTarget::none, SteerAction::next_mode, 0});
    int spacing = v.moving_spacing;
    // Coarser rays while moving buy frame rate; the still picture always refines to 1.
    if (ImGui::SliderInt("moving spacing", &spacing, 1, 8, "%d px")) {
      int p = 1;
      while (p * 2 <= spacing) p *= 2;
      set_spacing(p);
    }
    slider("zoom", SteerTarget::camera_zoom, s, 100, 3000, "%.0f mm", send);
    if (ImGui::Button("reset view"))
      send({ControlCommand::Kind::action, SteerTarget::none, SteerAction::reset_view, 0});
  }
  ImGui::End();
}

}  // namespace vista
