// Typed, error-reporting access to DICOM attributes (over DCMTK's dcmdata), by path in the file.
#pragma once

#include <filesystem>
#include <memory>
#include <optional>
#include <string>
#include <vector>

class DcmItem;
class DcmFileFormat;
class DcmTagKey;

namespace vista {

// A data set or a sequence item, with the file and the sequence path it came from, so every
// error names both ("rtplan.dcm: BeamSequence[2] > ControlPointSequence[0]: (300a,011e)
// GantryAngle: missing"). Does not own the item; the DicomFile it came from must outlive it.
class DicomItem {
 public:
  DicomItem(DcmItem* item, std::string file, std::string path)
      : item_(item), file_(std::move(file)), path_(std::move(path)) {}

  bool has(const DcmTagKey& tag) const;  // present and not empty
  // Strings with trailing padding removed; a missing attribute is nullopt or an error.
  std::optional<std::string> string(const DcmTagKey& tag) const;
  std::string required_string(const DcmTagKey& tag) const;
  // Every value of a numeric attribute (DS, IS, FD, FL, US, SS, UL, SL); empty when absent.
  std::vector<double> numbers(const DcmTagKey& tag) const;
  // Exactly `count` values (count 0: at least one); otherwise an error naming the attribute.
  std::vector<double> required_numbers(const DcmTagKey& tag, size_t count) const;
  double required_number(const DcmTagKey& tag) const;
  std::optional<double> number(const DcmTagKey& tag) const;
  // The items of a sequence attribute; empty when absent.
  std::vector<DicomItem> items(const DcmTagKey& sequence) const;
  std::vector<DicomItem> required_items(const DcmTagKey& sequence) const;

  // InputError unless (0008,0060) Modality is `modality`.
  void require_modality(const std::string& modality) const;

  // "file: path: (gggg,eeee) Name" for errors about one attribute.
  std::string where(const DcmTagKey& tag) const;
  std::string where() const;
  [[noreturn]] void fail(const DcmTagKey& tag, const std::string& what) const;
  [[noreturn]] void fail(const std::string& what) const;

  DcmItem* raw() const { return item_; }
  const std::string& file() const { return file_; }

 private:
  DcmItem* item_;
  std::string file_, path_;
};

// One DICOM file (Part 10, or a bare data set) loaded with DCMTK.
class DicomFile {
 public:
  // Throws InputError naming the file when it cannot be read or parsed. With
  // `without_pixels` the pixel data is not read (for scanning a directory).
  static DicomFile open(const std::filesystem::path& path, bool without_pixels = false);
  DicomFile(DicomFile&&) noexcept;
  DicomFile& operator=(DicomFile&&) noexcept;
  ~DicomFile();

  DicomItem dataset() const;
  const std::filesystem::path& path() const { return path_; }
  // Decompresses encapsulated pixel data (JPEG, JPEG-LS, RLE) in place; InputError if the
  // transfer syntax has no decoder here.
  void decompress() const;
  // The pixel data's bytes in little-endian order; InputError when missing.
  std::vector<uint8_t> pixel_bytes(size_t expected) const;

 private:
  DicomFile() = default;
  std::filesystem::path path_;
  std::unique_ptr<DcmFileFormat> file_;
};

// The attribute's DICOM dictionary name ("ImagePositionPatient"), for messages.
std::string tag_name(const DcmTagKey& tag);

}  // namespace vista
