# Colour templates of the blob detector (Sect. 6.1: "filtering the image for pre-defined colour
# templates and finding connected components"). Recalibrate for a room's light with
#   playmates perception calibrate --colour green --sample img.png:cx,cy,r ... --out hw/colours.yaml
#
# Space: OpenCV HSV of an 8-bit BGR image: hue 0..179 (degrees / 2), saturation and value
# 0..255. Hue and saturation do not change when a surface is lit more or less brightly, which
# is why the templates live here and not in RGB; value only cuts off pixels too dark for their
# hue to mean anything. A hue range whose first number is larger than its second wraps through
# 0 (e.g. [172, 8] for red).
# area: blob area in pixels of a reference_width-wide frame (scaled for other resolutions):
# smaller blobs are noise, larger ones are not one of our objects.
# display: BGR colour of the blob's outline in the debug image.
space: hsv
reference_width: 640
# Sphere diameters per size class, metres (docs/architecture.md): the size class of a blob is
# decided from its physical size (distance + pixel extent through hw/camera.yaml).
sizes:
  small: 0.06
  large: 0.12
colours:
  pink:   {hue: [148, 173], saturation: [70, 255], value: [20, 255], area: [40, 120000], display: [180, 105, 255]}
  blue:   {hue: [98, 126],  saturation: [90, 255], value: [20, 255], area: [40, 120000], display: [255, 120, 0]}
  green:  {hue: [42, 82],   saturation: [80, 255], value: [20, 255], area: [40, 120000], display: [0, 200, 0]}
  orange: {hue: [6, 20],    saturation: [110, 255], value: [25, 255], area: [40, 120000], display: [0, 140, 255]}
