// The file contract (docs/CONTRACT.md, from ../shared/CONTRACT.md): harness spec,
// result, ground truth. Coordinates are displayed-frame pixels, x right, y down.
// Fields may be added, never renamed or dropped.

export type Vec2 = [number, number];
export type Rgb = [number, number, number];

export interface ConnectorSpec {
  first_corner: Vec2;
  second_corner: Vec2;
  /** Real distance between the corners, mm (gives mm per pixel). */
  width_mm: number;
}

export interface CableSpec {
  id: string;
  label?: string;
  color_rgb: Rgb;
  /** Arc length to analyse from the start point, mm. */
  length_mm?: number;
  /** A clicked start point, pixels. */
  start_px?: Vec2;
  /** Distance of the start from first_corner along the connector edge, mm. */
  offset_mm?: number;
  /** Points the cable passes through, in the order it passes them from its start (an
   *  operator's correction); the estimate goes through each within D/2. */
  via_px?: Vec2[];
}

export interface HarnessSpec {
  version: 1;
  image?: string;
  connector: ConnectorSpec;
  /** Smallest cable diameter D, mm. */
  cable_diameter_mm: number;
  /** Listed from first_corner to second_corner. */
  cables: CableSpec[];
  exclude?: string[];
  /** Cables leave on the right of first→second on screen unless this is "left". */
  exit_side?: 'right' | 'left';
}

/** One cable of a free-cable spec (contract, "Free cables"): no connector, the cable given
 *  by one of its ends. */
export interface FreeCableSpec {
  id: string;
  label?: string;
  color_rgb: Rgb;
  /** A point on one end of the cable (its visible tip, or where it enters the photo). */
  start_px: Vec2;
  /** Unit vector of the direction the cable leaves `start_px`; without it the engine finds it. */
  start_dir?: Vec2;
  /** `start_px` is where the cable enters the photo, not its tip. */
  start_on_border?: boolean;
  /** This cable's own diameter, px, where diameters differ. */
  diameter_px?: number;
  length_mm?: number;
}

/** A spec without a connector (contract, "Free cables"). */
export interface FreeSpec {
  version: 1;
  image?: string;
  /** The smallest cable diameter D, px (or `cable_diameter_mm` with `mm_per_px`). */
  cable_diameter_px?: number;
  cable_diameter_mm?: number;
  mm_per_px?: number;
  cables: FreeCableSpec[];
  exclude?: string[];
}

/** Either kind of spec the engine takes. */
export type AnySpec = HarnessSpec | FreeSpec;

/** A spec with no connector is a free-cable spec. */
export function isFreeSpec(spec: AnySpec): spec is FreeSpec {
  return !('connector' in spec) || (spec as { connector?: unknown }).connector === undefined;
}

export type CableStatus = 'ok' | 'uncertain' | 'failed';

export interface CableResult {
  id: string;
  status: CableStatus;
  /** Centreline from the connector outward, original pixels, points ≤ D apart. */
  polyline: Vec2[];
  iterations: number;
  problems: string[];
  /** The engine's probability, 0–1, that the cable is correct by the contract's scoring. */
  confidence?: number;
  // Additions (allowed by the contract):
  label?: string;
  /** Why the cable failed, when it did. */
  error?: string;
  /** Time spent on this cable, ms. */
  elapsed_ms?: number;
  /** The fitted polynomial y(x) in the working frame; `frame` maps it to pixels. */
  model?: FittedModel | null;
  /** Per-iteration parameters, problem found and action taken. */
  history?: IterationSummary[];
  /** Present when this cable's estimate came from another algorithm than the result's:
   * FWP from the start answered for BWP, whose line missed the start (`forward_fallback`)
   * or ran off its mask (`support_check`). */
  algorithm?: 'fwp' | 'bwp';
  /** Present when this cable's curve runs within D/2 of the curve of another cable of its
   * colour for at least `SHARED_STRETCH_D` diameters on end: two cables cannot lie on one
   * path, so one of the two is wrong there (the driver's `sharedStretches`). */
  shares_curve_with?: SharedStretch[];
  /** The share of the curve (0–1) that does not run on the cable's own segmented pixels. */
  unsupported_share?: number;
  /** Live mode (`start_visibility`): present, true, when the frame did not show the cable's
   * start as the annotated frame did (a hand over the connector, say; for a free cable, its
   * end not found). The curve was guessed from there and the cable is not `ok`. */
  start_hidden?: true;
  /** Live mode (`occluder_check`): present, true, when the curve runs under something the
   * annotated frame did not have on the bench (a hand, a glove, a tool): what lies under it
   * was not seen, so the cable is not `ok`. */
  occluded?: true;
  /** Free cables: the crossings and branches the propagation chose a way through. */
  junctions?: number;
  /** Free cables: why the curve ended: it left the photo (`border`), reached `length_mm`
   * (`length`), found no more of the cable (`lost`: its visible end, or where it was lost),
   * or began to run back along itself (`retraced`). */
  end?: 'border' | 'length' | 'lost' | 'retraced';
  /** Harness cables (`free_tails`): the point of the curve where it leaves the y(x) model (a
   * loop or U-turn past the fan-out) and is followed on along its own tangent, as free
   * cables are; `junctions` and `end` then describe that tail. */
  free_tail_from_px?: Vec2;
}

/** Another cable of the same colour whose curve this one's runs along, and for how long. */
export interface SharedStretch {
  id: string;
  /** The longest stretch of this curve within D/2 of the other, diameters. */
  length_d: number;
}

export interface FittedModel {
  coefficients: number[];
  x_center: number;
  x_scale: number;
  order: number;
  x_range: Vec2;
}

export interface IterationSummary {
  params: EngineParams;
  success: boolean;
  init_ok: boolean;
  mp: number;
  mpc: number;
  captured: number;
  segmented: number;
  line_likelihood: number;
  start_error: number | null;
  problem: 'P1' | 'P2' | 'P3' | null;
  action: string | null;
  reverted: boolean;
}

export interface EngineParams {
  thr1: number;
  thr2: number;
  thr3: number;
  ws_depth: number;
  ws_half_height: number;
  mpc_max: number;
  mp_max: number;
}

/** The affine map from original pixels to the working frame (p_w = A·p + b). */
export interface WorkingFrameInfo {
  matrix: [number, number, number, number, number, number];
  size: Vec2;
  px_per_d: number;
}

export interface ResultFile {
  version: 1;
  image_size: Vec2;
  mm_per_px: number;
  cables: CableResult[];
  elapsed_ms: number;
  // Additions:
  image?: string;
  algorithm?: 'fwp' | 'bwp';
  critique?: boolean;
  px_per_d?: number;
  /** Which changes beyond the paper were on, one switch per change (`--without` names). */
  refinements?: Record<string, boolean>;
  /** The pipeline's options by stage (wasm-core/src/options.rs, `PipelineOptions`). */
  pipeline?: Record<string, Record<string, boolean | string>>;
  frame?: WorkingFrameInfo;
  timings_ms?: Record<string, number>;
  notices?: string[];
  /** The spec was a free-cable spec (no connector): every curve is followed from its start. */
  free_cables?: boolean;
}

export interface TruthCable {
  id: string;
  polyline: Vec2[];
  skip?: boolean;
  label?: string;
}

export interface TruthFile {
  version: 1;
  image_size?: Vec2;
  mm_per_px?: number;
  cables: TruthCable[];
}
