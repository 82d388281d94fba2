// DICOM attribute access over DCMTK with messages that name the file, sequence and attribute.
#include "io/dicom/dicom_item.h"

#include <dcmtk/config/osconfig.h>  // must come first among DCMTK headers
#include <dcmtk/dcmdata/dcdict.h>
#include <dcmtk/dcmdata/dcrledrg.h>
#include <dcmtk/dcmdata/dctk.h>
#include <dcmtk/dcmjpeg/djdecode.h>
#include <dcmtk/dcmjpls/djdecode.h>
#include <dcmtk/oflog/oflog.h>

#include <cmath>
#include <cstring>
#include <mutex>

#include "core/error.h"

namespace vista {
namespace {

std::string hex4(unsigned v) {
  static const char* digits = "0123456789abcdef";
  std::string s(4, '0');
  for (int i = 3; i >= 0; --i, v >>= 4) s[size_t(i)] = digits[v & 15u];
  return s;
}

// DCMTK's own logging would print half-sentences to stderr; Vista reports errors itself.
void quiet_dcmtk_once() {
  static std::once_flag once;
  std::call_once(once, [] {
    OFLog::configure(OFLogger::FATAL_LOG_LEVEL);
    DJDecoderRegistration::registerCodecs();
    DJLSDecoderRegistration::registerCodecs();
    DcmRLEDecoderRegistration::registerCodecs();
  });
}

DcmElement* find(DcmItem* item, const DcmTagKey& tag) {
  DcmElement* e = nullptr;
  if (item->findAndGetElement(tag, e).bad() || e == nullptr) return nullptr;
  return e;
}

}  // namespace

std::string tag_name(const DcmTagKey& tag) {
  DcmTag t(tag);  // getTagName is not const
  const char* name = t.getTagName();
  return "(" + hex4(tag.getGroup()) + "," + hex4(tag.getElement()) + ") " +
         (name ? name : "Unknown");
}

std::string DicomItem::where() const {
  return path_.empty() ? file_ : file_ + ": " + path_;
}
std::string DicomItem::where(const DcmTagKey& tag) const {
  return where() + ": " + tag_name(tag);
}
void DicomItem::fail(const DcmTagKey& tag, const std::string& what) const {
  throw InputError(where(tag), what);
}
void DicomItem::fail(const std::string& what) const {
  throw InputError(where(), what);
}

bool DicomItem::has(const DcmTagKey& tag) const {
  DcmElement* e = find(item_, tag);
  return e != nullptr && e->getLength() > 0;
}

std::optional<std::string> DicomItem::string(const DcmTagKey& tag) const {
  DcmElement* e = find(item_, tag);
  if (e == nullptr || e->getLength() == 0) return std::nullopt;
  OFString s;
  if (e->getOFStringArray(s).bad()) fail(tag, "cannot be read as text");
  std::string out(s.c_str());
  while (!out.empty() && (out.back() == ' ' || out.back() == '\0')) out.pop_back();
  while (!out.empty() && out.front() == ' ') out.erase(out.begin());
  return out;
}

std::string DicomItem::required_string(const DcmTagKey& tag) const {
  auto s = string(tag);
  if (!s || s->empty()) fail(tag, "missing (required here)");
  return *s;
}

std::vector<double> DicomItem::numbers(const DcmTagKey& tag) const {
  DcmElement* e = find(item_, tag);
  std::vector<double> out;
  if (e == nullptr || e->getLength() == 0) return out;
  const unsigned long n = e->getVM();
  out.reserve(n);
  for (unsigned long k = 0; k < n; ++k) {
    OFCondition c;
    double v = 0.0;
    switch (e->ident()) {
      case EVR_DS:
      case EVR_FD:
      case EVR_OD: {
        Float64 x;
        c = e->getFloat64(x, k);
        v = x;
        break;
      }
      case EVR_FL:
      case EVR_OF: {
        Float32 x;
        c = e->getFloat32(x, k);
        v = x;
        break;
      }
      case EVR_IS:
      case EVR_SL: {
        Sint32 x;
        c = e->getSint32(x, k);
        v = x;
        break;
      }
      case EVR_UL: {
        Uint32 x;
        c = e->getUint32(x, k);
        v = x;
        break;
      }
      case EVR_US: {
        Uint16 x;
        c = e->getUint16(x, k);
        v = x;
        break;
      }
      case EVR_SS: {
        Sint16 x;
        c = e->getSint16(x, k);
        v = x;
        break;
      }
      default:
        fail(tag,
             "is not a numeric attribute (VR " + std::string(DcmVR(e->ident()).getVRName()) + ")");
    }
    if (c.bad()) fail(tag, "value " + std::to_string(k + 1) + " is not a number");
    if (!std::isfinite(v)) fail(tag, "value " + std::to_string(k + 1) + " is not finite");
    out.push_back(v);
  }
  return out;
}

std::vector<double> DicomItem::required_numbers(const DcmTagKey& tag, size_t count) const {
  std::vector<double> v = numbers(tag);
  if (v.empty()) fail(tag, "missing (required here)");
  if (count != 0 && v.size() != count)
    fail(tag, "has " + std::to_string(v.size()) + " values; expected " + std::to_string(count));
  return v;
}

double DicomItem::required_number(const DcmTagKey& tag) const {
  return required_numbers(tag, 1)[0];
}

std::optional<double> DicomItem::number(const DcmTagKey& tag) const {
  std::vector<double> v = numbers(tag);
  if (v.empty()) return std::nullopt;
  return v[0];
}

void DicomItem::require_modality(const std::string& modality) const {
  const std::string m = string(DCM_Modality).value_or("");
  if (m != modality) fail(DCM_Modality, "is '" + m + "', not " + modality);
}

std::vector<DicomItem> DicomItem::items(const DcmTagKey& sequence) const {
  std::vector<DicomItem> out;
  DcmSequenceOfItems* seq = nullptr;
  if (item_->findAndGetSequence(sequence, seq).bad() || seq == nullptr) return out;
  DcmTag t(sequence);
  const std::string prefix = (path_.empty() ? "" : path_ + " > ") + t.getTagName();
  for (unsigned long k = 0; k < seq->card(); ++k)
    out.emplace_back(seq->getItem(k), file_, prefix + "[" + std::to_string(k) + "]");
  return out;
}

std::vector<DicomItem> DicomItem::required_items(const DcmTagKey& sequence) const {
  std::vector<DicomItem> v = items(sequence);
  if (v.empty()) fail(sequence, "missing or empty (required here)");
  return v;
}

DicomFile::DicomFile(DicomFile&&) noexcept = default;
DicomFile& DicomFile::operator=(DicomFile&&) noexcept = default;
DicomFile::~DicomFile() = default;

DicomFile DicomFile::open(const std::filesystem::path& path, bool without_pixels) {
  quiet_dcmtk_once();
  DicomFile f;
  f.path_ = path;
  f.file_ = std::make_unique<DcmFileFormat>();
  std::error_code ec;
  if (!std::filesystem::is_regular_file(path, ec))
    throw InputError(path.string(), "not a readable file");
  const OFCondition c =
      without_pixels ? f.file_->loadFileUntilTag(path.c_str(), EXS_Unknown, EGL_noChange,
                                                 DCM_MaxReadLength, ERM_autoDetect, DCM_PixelData)
                     : f.file_->loadFile(path.c_str(), EXS_Unknown, EGL_noChange, DCM_MaxReadLength,
                                         ERM_autoDetect);
  if (c.bad())
    throw InputError(path.string(), std::string("not a readable DICOM file (") + c.text() + ")");
  // A bare data set is accepted, but anything without an SOP class is not DICOM to us.
  if (!f.dataset().has(DCM_SOPClassUID))
    throw InputError(path.string(),
                     "not a DICOM object: " + tag_name(DCM_SOPClassUID) + " is missing");
  return f;
}

DicomItem DicomFile::dataset() const {
  return DicomItem(file_->getDataset(), path_.filename().string(), "");
}

void DicomFile::decompress() const {
  DcmDataset* ds = file_->getDataset();
  if (ds->getOriginalXfer() == EXS_LittleEndianExplicit ||
      ds->getOriginalXfer() == EXS_LittleEndianImplicit)
    return;
  const OFCondition c = ds->chooseRepresentation(EXS_LittleEndianExplicit, nullptr);
  if (c.bad() || !ds->canWriteXfer(EXS_LittleEndianExplicit))
    throw InputError(path_.string(), std::string("pixel data in transfer syntax '") +
                                         DcmXfer(ds->getOriginalXfer()).getXferName() +
                                         "' cannot be decoded (" + c.text() + ")");
}

std::vector<uint8_t> DicomFile::pixel_bytes(size_t expected) const {
  DcmDataset* ds = file_->getDataset();
  DcmElement* e = find(ds, DCM_PixelData);
  const DicomItem where = dataset();
  if (e == nullptr) where.fail(DCM_PixelData, "missing");
  const size_t have = e->getLength();
  if (have < expected)
    where.fail(DCM_PixelData, "has " + std::to_string(have) + " bytes; the image attributes need " +
                                  std::to_string(expected) + " (truncated file?)");
  std::vector<uint8_t> out(expected);
  if (e->ident() == EVR_OW) {
    Uint16* w = nullptr;
    if (e->getUint16Array(w).bad() || w == nullptr)
      where.fail(DCM_PixelData, "cannot be read (truncated file?)");
    for (size_t i = 0; i < expected; ++i) out[i] = uint8_t(i % 2 ? w[i / 2] >> 8 : w[i / 2]);
  } else {
    Uint8* b = nullptr;
    if (e->getUint8Array(b).bad() || b == nullptr)
      where.fail(DCM_PixelData, "cannot be read (truncated file?)");
    std::memcpy(out.data(), b, expected);
  }
  return out;
}

}  // namespace vista
