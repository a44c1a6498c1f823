# Colour templates of the blob detector (Sect. 6.1: "filtering the image for pre-defined colour
# templates and finding connected components"). Recalibrate for a room's light with
#   playmates perception calibrate --colour green --sample img.png:cx,cy,r ... --background empty.png --out hw/colours.yaml
# and see what each template takes in a recorded frame with
#   playmates perception check frame.png
#
# Space: OpenCV HSV of an 8-bit BGR image: hue 0..179 (degrees / 2), saturation and value
# 0..255. Hue and saturation do not change when a surface is lit more or less brightly, which
# is why the templates live here and not in RGB; value only cuts off pixels too dark for their
# hue to mean anything (it is the same low floor for every colour, so darker light than the
# calibration's does not cut the shaded side of an object). A hue range whose first number is
# larger than its second wraps through 0 (e.g. [172, 8] for red).
# saturation_core (optional): a blob's mean saturation must reach it, and a component that
# falls short or is not round keeps only its pixels that reach it. Orange needs it: wood,
# cardboard, skin and brown books share orange's hue and differ from the toys in saturation
# only, and a warm light or white balance raises theirs (docs/perception.md).
# area: blob area in pixels of a reference_width-wide frame (scaled for other resolutions):
# smaller blobs are noise, larger ones are not one of our objects.
# display: BGR colour of the blob's outline in the debug image.
#
# The shipped bounds are made for the simulated playground's paints (playmates_sim.render.PALETTE)
# under light 0.5-1.3 and white balance within +-10 % of neutral, and keep wood (oak, walnut,
# cherry), cardboard, skin and brown books out (docs/perception.md, "How well it works").
space: hsv
reference_width: 640
# Sphere diameters per size class, metres (docs/architecture.md): the size class of a blob is
# decided from its physical size (distance + pixel extent through hw/camera.yaml).
sizes:
  small: 0.06
  large: 0.12
# The detector's settings (playmates.perception.settings.DetectorSettings; every one is also a
# blob_detector node parameter). merge_*: when fragments of one colour (an object cut by a pole
# or its own shadow) are joined; whole_fill: a fragment that fills this much of its smallest
# circle is an object by itself and is never joined to another whole one; min_fill: blobs more
# ragged than this are dropped; max_fragments and coarse_above bound the cost when a template
# lights up much of the frame; opening cuts 1-2 px bridges between objects.
detector:
  scale: 2
  merge_gap: 1.0
  merge_max_aspect: 1.45
  merge_min_fill: 0.45
  whole_fill: 0.8
  min_fill: 0.4
  size_tolerance: 1.6
  max_fragments: 12
  coarse_above: 0.4
  opening: true
# Colour-cast correction before thresholding: none, grey_world (the frame's mean is taken to have
# the reference's balance, grey without one) or patch (the same over region: x, y, w, h fractions
# of the frame holding a neutral patch). Calibration writes the reference of the room it saw.
white_balance:
  mode: none
colours:
  pink:   {hue: [149, 173], saturation: [90, 195], value: [20, 255], area: [40, 120000], display: [180, 105, 255]}
  blue:   {hue: [98, 120],  saturation: [90, 255], value: [20, 255], area: [40, 120000], display: [255, 120, 0]}
  green:  {hue: [42, 82],   saturation: [95, 255], value: [20, 255], area: [40, 120000], display: [0, 200, 0]}
  orange: {hue: [4, 22],    saturation: [170, 255], value: [20, 255], area: [40, 120000], saturation_core: 200, display: [0, 140, 255]}
