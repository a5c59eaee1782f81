// Rendering measured / SubEdit / our BSSRDFs on meshes (paper §V, DESIGN §1.5): the planar sample
// is mapped onto a mesh (UVs or a projection, in mm), pass 1 computes the transmitted irradiance at
// every vertex (directional, point, spot, stripe-projector, back and ambient lights; BVH shadow
// rays; Fresnel), pass 2 integrates R^_d over the surface with the hierarchical method of Jensen &
// Buhler 2002 (octree, OpenCL), and the per-vertex radiance is rasterized into an image.
#pragma once
#include <array>
#include <cstddef>
#include <cstdint>
#include <memory>
#include <string>
#include <vector>

#include "lucent/context.hpp"
#include "lucent/export.hpp"
#include "lucent/image.hpp"
#include "lucent/mesh.hpp"
#include "lucent/model.hpp"
#include "lucent/progress.hpp"
#include "lucent/sample.hpp"

LUCENT_API_BEGIN
namespace lucent {

using Rgb = std::array<double, 3>;  ///< linear RGB (the same alias as acquire.hpp's)
struct Vec3d {
  double x = 0, y = 0, z = 0;
};

// ---- mapping the planar sample onto the surface --------------------------------------------------

enum class MappingMode {
  Auto,       ///< UV when the mesh has TEXCOORD_0, else triplanar
  UV,         ///< TEXCOORD_0 scaled by mm_per_uv
  Planar,     ///< projection along `axis`
  Triplanar,  ///< per vertex, projection along the axis its normal is closest to
};
/// What happens where the material coordinate leaves the sample (W x H pixels).
enum class WrapMode { Repeat, Mirror, Clamp };

const char* to_string(MappingMode m);
const char* to_string(WrapMode w);
MappingMode mapping_mode_from_string(const std::string& s);  ///< throws InputError
WrapMode wrap_mode_from_string(const std::string& s);        ///< throws InputError

struct MappingOptions {
  MappingMode mode = MappingMode::Auto;
  /// UV mode: millimetres per UV unit; 0 = the UV map's mean scale sqrt(surface mm^2 / UV area),
  /// so the sample keeps its physical size on average.
  double mm_per_uv = 0;
  WrapMode wrap = WrapMode::Mirror;         ///< mirror: the material continues without seams
  Vec3d axis{0, 0, 1};                      ///< planar: projection axis in mesh coordinates
  double offset_x_mm = 0, offset_y_mm = 0;  ///< shift of the sample on the surface
  /// Scene scale: millimetres per mesh unit; 0 = fit the largest extent to fit_size_mm.
  double mm_per_unit = 0;
  /// Largest extent of the object when mm_per_unit = 0; 0 = kFitWindows x the sample's window
  /// radius R x pitch, a size at which thin parts are translucent and thick ones are not.
  double fit_size_mm = 0;
  /// Refinement: edges longer than this are split (the renderer is vertex based, §V);
  /// 0 = kEdgePitches x the sample pitch.
  double max_edge_mm = 0;
  std::size_t max_vertices = 600000;  ///< refinement stops here (a warning says so)
};
constexpr double kFitWindows = 10.0;
constexpr double kEdgePitches = 1.5;

/// The sample geometry a mapping needs (the same for a sample and the models fitted to it).
struct MaterialGeometry {
  int width = 0, height = 0, radius = 0;
  double pitch_mm = 0;
  static MaterialGeometry of(const Sample& s) { return {s.width(), s.height(), s.radius(), s.pitch_mm()}; }
  static MaterialGeometry of(const Model& m) { return {m.width(), m.height(), m.radius(), m.pitch_mm()}; }
};

// ---- lights and camera ---------------------------------------------------------------------------

enum class LightType {
  Directional,  ///< parallel light from `direction`
  Point,        ///< at `position`
  Spot,         ///< at `position`, towards `target`, cone of half-angle cone_deg (soft edge falloff_deg)
  Stripe,       ///< a projector at `position` towards `target` casting stripes (paper Fig. 1c-d)
  Back,         ///< directional from behind the object as the camera sees it (Fig. 6c, 7b)
  Ambient,      ///< uniform sky from `direction` (up), (1 + n.up) / 2, no shadows
};
const char* to_string(LightType t);
LightType light_type_from_string(const std::string& s);  ///< throws InputError

/// A light. Positions and targets are in mesh coordinates (the file's units). `intensity` x
/// `color` is the irradiance at normal incidence that the light delivers at its target (point,
/// spot, stripe: at `target`, falling off as 1/r^2 around it; directional, back: everywhere).
struct Light {
  LightType type = LightType::Directional;
  Rgb color{1, 1, 1};
  double intensity = 1;
  Vec3d direction{0, 1, 1};  ///< directional: towards the light; ambient: up
  Vec3d position{0, 0, 0};
  Vec3d target{0, 0, 0};
  bool auto_target = true;  ///< target = the object's centre
  double cone_deg = 25, falloff_deg = 5;
  double period_mm = 2.0;      ///< stripe period on the plane through the target, in mm
  double duty = 0.5;           ///< lit fraction of a period
  double orientation_deg = 0;  ///< stripe direction in the projector image (0 = vertical stripes)
  double elevation_deg = 25;   ///< back light: above the view axis
  bool shadows = true;
  /// direction / position / target are in the camera's frame (x right, y up, z towards the
  /// viewer, origin at the object's centre, in units of the object's bounding radius).
  bool camera_relative = false;
};

struct CameraOptions {
  bool auto_frame = true;                            ///< eye from azimuth / elevation, distance to fit the object
  Vec3d eye{0, 0, 5}, target{0, 0, 0}, up{0, 1, 0};  ///< mesh coordinates (used when !auto_frame)
  double fov_deg = 30;                               ///< vertical field of view
  double azimuth_deg = 30, elevation_deg = 20;       ///< auto-framing: around `up`, from +z towards +x
  double margin = 1.08;                              ///< auto-framing: bounding sphere x margin fills the view
  double aspect = 4.0 / 3.0;                         ///< image width / height (auto-framing fits both directions)
};

/// The default lighting when a scene gives none: a key light from the upper left of the camera,
/// a weak ambient sky.
std::vector<Light> default_lights();

/// An unshadowed ambient sky from above the camera, of the given intensity (the fill light of
/// default_lights() and of the CLI's lighting presets).
Light ambient_sky(double intensity);

// ---- integration -----------------------------------------------------------------------------

enum class Integrator {
  Hierarchical,  ///< Jensen & Buhler 2002 octree (default)
  BruteForce,    ///< every vertex pair inside the support (the reference)
};

struct IntegratorOptions {
  Integrator method = Integrator::Hierarchical;
  /// A node is used whole when the query is outside it and area / dist^2 < epsilon (with
  /// power_cut: its power in place of its area, see below).
  double epsilon = 0.05;
  /// The opening criterion weighs a node by its light: used whole when max(P, A e / 4) / dist^2 <
  /// epsilon e, P the luminance of the node's area-weighted irradiance, A its area, e the mesh's
  /// mean irradiance; a node whose vertices receive no light is skipped (exact). Under even light
  /// it is Jensen & Buhler's area / dist^2 < epsilon; under a key light it spends the evaluations
  /// where the light is (on the dragon about half the RMS at the same speed: docs/rendering.md).
  /// false: area / dist^2. The relighting cache, whose light changes, always uses the area.
  bool power_cut = true;
  int leaf_size = 8;  ///< vertices per octree leaf
  /// A node used whole is evaluated by a 3-point rule along the direction to the query over the
  /// node's spread (its covariance): second-order accurate, 3 evaluations; false: once at its
  /// position (Jensen & Buhler's original).
  bool node_quadrature = false;
  /// A node that covers part of the window's edge (|d_x| or |d_y| = R x range scale in the sample
  /// plane of its representative or of the query), where R^_d jumps to 0, is descended rather
  /// than used whole: one value would stand for members on both sides of the jump.
  bool window_edges = false;
  /// A node used whole stands for its members' material by area-weighted mean tables (the mean
  /// radial knots G and mean entry factors f of its vertices' material points; docs/rendering.md),
  /// built once per octree and model; false: by its representative vertex's material point alone.
  /// Ours and SubEdit models; measured samples always use the representative.
  bool material_average = true;
  /// Node position for the whole-node evaluation: irradiance-weighted (Jensen & Buhler) or
  /// area-weighted (light-independent, what the relighting cache needs).
  bool irradiance_weighted = true;
  /// Radiance L = M / pi times F_t(theta_o) / Fbar_t (the exit Fresnel of eq. 1, normalised so
  /// that the exitance M is kept); false: L = M / pi.
  bool exit_fresnel = true;
  /// 1: every vertex; k > 1: only every k-th vertex in octree order is integrated (the others get
  /// 0): benchmarks time the brute force on a subset.
  int query_stride = 1;
  /// Relighting only: > 0 aggregates the cached entries on a coarser cut, the nodes with
  /// area / dist^2 < cut_epsilon: each holds the area-weighted mean of its pieces' weights (the
  /// walk at `epsilon` inside it), exact where the irradiance is uniform over it. A frame then
  /// costs the coarse cut's entries while the geometry keeps the fine cut's accuracy.
  double cut_epsilon = 0;
};

/// Options for relight_cache(): the walk at the default epsilon, its entries aggregated on the
/// cut at cut_epsilon 0.15 (a frame's cost is the number of cached entries alone), area-centroid
/// node positions (light-independent), representatives' material points (material_average off).
IntegratorOptions relight_options();

/// Refractive index used when a scene gives none (the acquisition's default materials).
constexpr double kDefaultIor = 1.5;

/// A material to render: a measured sample (its tabulated R_d) or a model (ours or SubEdit, with
/// its edit maps). Exactly one of the two pointers is set; the renderer does not own it.
struct RenderMaterial {
  const Sample* sample = nullptr;
  const Model* model = nullptr;
  std::string label;  ///< "measured", "SubEdit", "ours" by default
  MaterialGeometry geometry() const;
  /// "measured", "subedit" or "ours".
  std::string kind() const;
};

// ---- results -------------------------------------------------------------------------------------

using Rgbf = std::array<float, 3>;

struct SurfaceReport {
  std::size_t input_vertices = 0, input_triangles = 0;
  std::size_t vertices = 0, triangles = 0;  ///< after refinement
  int refine_passes = 0;
  bool vertex_cap_hit = false;
  double mm_per_unit = 0, extent_mm = 0, max_edge_mm = 0, mean_edge_mm = 0;
  double area_mm2 = 0;
  MappingMode mapping = MappingMode::Auto;  ///< the mode used (Auto resolved)
  double mm_per_uv = 0;                     ///< UV mode: the scale used
  double support_mm = 0;                    ///< radius beyond which R^_d is 0 (range edits included)
  double mean_support_vertices = 0;         ///< vertices within support_mm of a vertex, on average
  std::vector<std::string> warnings;
};

struct Pass1Result {
  std::vector<Rgbf> irradiance;  ///< transmitted irradiance E_t per vertex (after Fresnel)
  double seconds = 0;            ///< wall time (kernel + transfers)
  std::size_t shadow_rays = 0;
};

struct Pass2Result {
  std::vector<Rgbf> exitance;  ///< M per vertex (power per mm^2, same unit as E)
  std::vector<Rgbf> radiance;  ///< L per vertex towards the camera
  double seconds = 0;          ///< wall time of pass 2 (node sums, traversal, readback)
  double octree_seconds = 0;   ///< building the octree (first use only; cached after)
  std::size_t octree_nodes = 0, octree_bytes = 0;
  std::size_t evaluations = 0;          ///< R^_d evaluations (pair or node)
  std::size_t device_bytes = 0;         ///< device memory held by pass 2
  std::size_t node_material_bytes = 0;  ///< of which the nodes' material averages
  double node_material_seconds = 0;     ///< building them (first use with a model only; cached after)
};

struct CameraFrame {
  Vec3d eye, target, up;
  double fov_deg = 30;
};

class RelightCache;

/// Renders one mesh with any number of materials of one sample geometry. Construction maps and
/// refines the mesh and builds the BVH; the octree is built on first use.
class Renderer {
 public:
  Renderer(const Context& ctx, const Mesh& mesh, const MappingOptions& mapping, const MaterialGeometry& geometry,
           ProgressFn progress = {});
  ~Renderer();
  Renderer(Renderer&&) noexcept;
  Renderer& operator=(Renderer&&) noexcept;

  const SurfaceReport& report() const;
  /// The refined mesh in millimetres (object centred), with normals: what is rendered.
  const Mesh& surface_mesh() const;
  /// Mesh coordinates -> renderer millimetres.
  Vec3d to_mm(Vec3d p) const;

  CameraFrame camera(const CameraOptions& options) const;
  /// Pass 1 (kernel irradiance.cl): E_t per vertex for `lights`, with shadows and entry Fresnel at
  /// index `ior`. Back lights need the camera.
  Pass1Result irradiance(const std::vector<Light>& lights, const CameraFrame& camera, double ior) const;
  /// The same on the CPU in double precision (the kernel's reference).
  std::vector<std::array<double, 3>> irradiance_reference(const std::vector<Light>& lights, const CameraFrame& camera,
                                                          double ior) const;
  /// Pass 2 (kernel integrate.cl): exitance and radiance per vertex. The material must have the
  /// geometry the renderer was built for. Throws InputError otherwise.
  Pass2Result integrate(const RenderMaterial& material, const std::vector<Rgbf>& irradiance,
                        const IntegratorOptions& options, const CameraFrame& camera, double ior);
  /// CPU double-precision reference of pass 2 (the same traversal, or every pair for BruteForce).
  std::vector<std::array<double, 3>> integrate_reference(const RenderMaterial& material,
                                                         const std::vector<Rgbf>& irradiance,
                                                         const IntegratorOptions& options);
  /// Relighting: the octree cut and per-entry weights of `material` cached on the device (with
  /// area-weighted node positions); each frame is then a node-irradiance update and a sparse
  /// weighted sum.
  std::unique_ptr<RelightCache> relight_cache(const RenderMaterial& material, const IntegratorOptions& options);

  /// Rasterizes per-vertex radiance (z-buffer, perspective-correct barycentric interpolation) at
  /// width x height with ssaa x ssaa samples per pixel: an RGBA image, linear radiance over black
  /// (so premultiplied by coverage), alpha = the object's coverage of the pixel.
  Image rasterize(const std::vector<Rgbf>& radiance, const CameraFrame& camera, int width, int height,
                  int ssaa = 2) const;

  struct Impl;

 private:
  std::unique_ptr<Impl> impl_;
};

/// The cached cut of Renderer::relight_cache().
class RelightCache {
 public:
  ~RelightCache();
  /// Exitance per vertex for new irradiance (the cut and weights stay).
  std::vector<Rgbf> exitance(const std::vector<Rgbf>& irradiance, double* seconds = nullptr);
  std::size_t entries() const;
  std::size_t device_bytes() const;
  double build_seconds() const;

  struct Impl;
  explicit RelightCache(std::unique_ptr<Impl> impl);

 private:
  std::unique_ptr<Impl> impl_;
};

// ---- scene files -----------------------------------------------------------------------------------

/// Everything `lucent render` needs besides the command line (docs/rendering.md, "Scene file").
struct RenderScene {
  std::string mesh;                    ///< a .glb / .gltf path, or "procedural:<name>" (procedural_mesh_names())
  std::string sample, subedit, model;  ///< material files: measured sample atlas, SubEdit model, our model
  MappingOptions mapping;
  std::vector<Light> lights;  ///< empty: default_lights()
  CameraOptions camera;
  int width = 800, height = 600, ssaa = 2;
  double exposure = 0;                ///< 0: automatic (the reference rendering's bright end at 0.9)
  Rgb background{0.03, 0.03, 0.035};  ///< linear display value behind the object
  IntegratorOptions integrator;
  double ior = kDefaultIor;
};

/// Reads a JSON scene file. Relative paths are taken relative to the file's folder. Throws
/// InputError naming the file and the JSON path ("lights[1].cone_deg") for invalid JSON, unknown
/// keys (typos), wrong types and values out of range.
RenderScene read_render_scene(const std::string& path);

// ---- pictures --------------------------------------------------------------------------------------

/// Exposure that puts the 99th percentile of the luminance of the covered pixels (alpha > 0.5) of a
/// linear RGBA rendering at 0.9 (1 when nothing is covered or it is black).
double auto_exposure(const Image& rendering);

/// Mean over covered pixels of sum_c |a - ref| / sum_c ref (the Table-I error of an image), and the
/// per-pixel map (NaN where the reference is uncovered or darker than 1e-3 of its bright end).
double relative_error(const Image& a, const Image& ref, std::vector<float>* map = nullptr);

struct SheetOptions {
  double exposure = 1;                ///< applied to every panel (linear), then sRGB
  Rgb background{0.03, 0.03, 0.035};  ///< linear display value behind the object
  int reference = 0;                  ///< panel the error maps compare against; -1: no error maps
  double error_max = 0.25;            ///< heat-map range [0, error_max]
};

/// Renderings side by side, captioned with `labels`; below each but the reference, its relative
/// error against the reference as a magma heat map with a colour bar. Display-encoded RGB.
Image comparison_sheet(const std::vector<Image>& renders, const std::vector<std::string>& labels,
                       const SheetOptions& options);

/// A rendering (linear RGB premultiplied by coverage, alpha = coverage; rasterize() over black) as
/// a display image: exposure x RGB over `background` (linear), sRGB encoded, alpha dropped.
Image display_image(const Image& rendering, double exposure, Rgb background = {0.03, 0.03, 0.035});

/// Relative RMS difference sqrt(sum (a - b)^2 / sum b^2) over every channel of every vertex.
double relative_rms(const std::vector<Rgbf>& a, const std::vector<Rgbf>& b);

}  // namespace lucent
LUCENT_API_END
