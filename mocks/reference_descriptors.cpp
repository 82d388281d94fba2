// The reference devices' report descriptors, item by item.
#include "mocks/reference_descriptors.h"

namespace vista::mocks {

std::span<const uint8_t> extreme_3d_pro_descriptor() {
  static const uint8_t d[] = {
      0x05, 0x01,                          // Usage Page (Generic Desktop)
      0x09, 0x04,                          // Usage (Joystick)
      0xA1, 0x01,                          // Collection (Application)
      0xA1, 0x02,                          //   Collection (Logical)
      0x75, 0x0A, 0x95, 0x02,              //     10 bits x 2
      0x15, 0x00, 0x26, 0xFF, 0x03,        // Logical 0..1023
      0x35, 0x00, 0x46, 0xFF, 0x03,        // Physical 0..1023
      0x09, 0x30, 0x09, 0x31,              //     Usage (X), Usage (Y)
      0x81, 0x02,                          //     Input (Data, Variable, Absolute)
      0x75, 0x04, 0x95, 0x01,              //     4 bits x 1
      0x25, 0x07,                          //     Logical Maximum (7)
      0x46, 0x3B, 0x01,                    //     Physical Maximum (315)
      0x66, 0x14, 0x00,                    //     Unit (English rotation, degrees)
      0x09, 0x39,                          //     Usage (Hat switch)
      0x81, 0x42,                          //     Input (Data, Variable, Absolute, Null state)
      0x65, 0x00,                          //     Unit (none)
      0x75, 0x08, 0x95, 0x01,              //     8 bits x 1
      0x26, 0xFF, 0x00, 0x46, 0xFF, 0x00,  // Logical and Physical Maximum (255)
      0x09, 0x35,                          //     Usage (Rz)
      0x81, 0x02,                          //     Input
      0x05, 0x09,                          //     Usage Page (Button)
      0x19, 0x01, 0x29, 0x08,              //     Usage Minimum (1), Maximum (8)
      0x75, 0x01, 0x95, 0x08,              //     1 bit x 8
      0x25, 0x01, 0x45, 0x01,              //     Logical and Physical Maximum (1)
      0x81, 0x02,                          //     Input
      0x05, 0x01,                          //     Usage Page (Generic Desktop)
      0x75, 0x08, 0x95, 0x01,              //     8 bits x 1
      0x26, 0xFF, 0x00, 0x46, 0xFF, 0x00,  // Logical and Physical Maximum (255)
      0x09, 0x36,                          //     Usage (Slider)
      0x81, 0x02,                          //     Input
      0x05, 0x09,                          //     Usage Page (Button)
      0x19, 0x09, 0x29, 0x0C,              //     Usage Minimum (9), Maximum (12)
      0x75, 0x01, 0x95, 0x04,              //     1 bit x 4
      0x25, 0x01, 0x45, 0x01,              //     Logical and Physical Maximum (1)
      0x81, 0x02,                          //     Input
      0x95, 0x04, 0x81, 0x01,              //     4 bits padding (Constant)
      0xC0,                                //   End Collection
      0xC0,                                // End Collection
  };
  return d;
}

std::span<const uint8_t> space_navigator_descriptor() {
  static const uint8_t d[] = {
      0x05, 0x01,                          // Usage Page (Generic Desktop)
      0x09, 0x08,                          // Usage (Multi-axis Controller)
      0xA1, 0x01,                          // Collection (Application)
      0xA1, 0x00,                          //   Collection (Physical)
      0x85, 0x01,                          //     Report ID (1): translation
      0x16, 0xA2, 0xFE, 0x26, 0x5E, 0x01,  // Logical -350..350
      0x36, 0x88, 0xFA, 0x46, 0x78, 0x05,  // Physical -1400..1400
      0x09, 0x30, 0x09, 0x31, 0x09, 0x32,  // Usage (X), (Y), (Z)
      0x75, 0x10, 0x95, 0x03,              //     16 bits x 3
      0x81, 0x06,                          //     Input (Data, Variable, Relative)
      0xC0,                                //   End Collection
      0xA1, 0x00,                          //   Collection (Physical)
      0x85, 0x02,                          //     Report ID (2): rotation
      0x09, 0x33, 0x09, 0x34, 0x09, 0x35,  // Usage (Rx), (Ry), (Rz)
      0x75, 0x10, 0x95, 0x03,              //     16 bits x 3
      0x81, 0x06,                          //     Input (Data, Variable, Relative)
      0xC0,                                //   End Collection
      0xA1, 0x02,                          //   Collection (Logical)
      0x85, 0x03,                          //     Report ID (3): buttons
      0x05, 0x09,                          //     Usage Page (Button)
      0x19, 0x01, 0x29, 0x02,              //     Usage Minimum (1), Maximum (2)
      0x15, 0x00, 0x25, 0x01, 0x35, 0x00, 0x45, 0x01, 0x75, 0x01, 0x95, 0x02,  //     1 bit x 2
      0x81, 0x02,                                                              //     Input
      0x95, 0x0E, 0x81, 0x03,  //     14 bits padding
      0xC0,                    //   End Collection
      0xC0,                    // End Collection
  };
  return d;
}

}  // namespace vista::mocks
