// A scene's dose from the dose engine over the NIU link: the engine started on loopback
// (source = "engine") or a running vista-dosed (source = "link"), the first complete revision
// taken as the scene's dose.
#pragma once

#include <functional>
#include <memory>
#include <string>
#include <vector>

#include "core/beam_geometry.h"
#include "io/scene_description.h"
#include "render/volume.h"

namespace vista {

class DoseServer;

// The commissioned dose engine serving `beams` on `anatomy` (values minus `hu_offset` are HU)
// on a loopback port (0: one of its own), started. Throws InputError naming the scene's [dose]
// table.
std::unique_ptr<DoseServer> start_dose_engine(const DoseDescription& d, const RenderVolume* anatomy,
                                              double hu_offset, const std::vector<Beam>& beams,
                                              const std::function<void(const std::string&)>& say,
                                              uint16_t port = 0);

// `anatomy` (values minus `hu_offset` are HU) is the CT for source = "engine". Throws
// InputError naming the scene's [dose] table when the engine cannot start or no complete
// revision arrives within its wait. `summary` gets one line on what crossed the link.
std::unique_ptr<RenderVolume> streamed_dose(const DoseDescription& d, const RenderVolume* anatomy,
                                            double hu_offset, const std::vector<Beam>& beams,
                                            const std::function<void(const std::string&)>& say,
                                            std::string* summary);

}  // namespace vista
