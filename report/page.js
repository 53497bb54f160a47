// The comparison page of `twopass report`: decodes the embedded linear images (gzip, half
// floats in byte planes), shows them through the baked OCIO view at the chosen exposure, a
// split view between any two, a false-colour error against the reference and a frame strip.
// Everything comes from the page itself: no network, no external script or font.
'use strict';

const HALF_TO_FLOAT = (() => {
  const table = new Float32Array(65536);
  for (let bits = 0; bits < 65536; bits++) {
    const sign = bits & 0x8000 ? -1 : 1, exponent = (bits >> 10) & 31, mantissa = bits & 1023;
    if (exponent === 0) table[bits] = sign * mantissa * 2 ** -24;
    else if (exponent === 31) table[bits] = mantissa ? NaN : sign * Infinity;
    else table[bits] = sign * (1 + mantissa / 1024) * 2 ** (exponent - 15);
  }
  return table;
})();

// Magma-like, dark for small errors, bright for large ones.
const ERROR_COLOURS = [[0, 0, 4], [40, 11, 84], [101, 21, 110], [159, 42, 99], [212, 72, 66], [245, 125, 21],
  [250, 193, 39], [252, 255, 164]];
const ERROR_DECADES = 4;  // the colour scale spans 10^-4 .. 1

function bytesOfBase64(text) {
  const binary = atob(text);
  const bytes = new Uint8Array(binary.length);
  for (let i = 0; i < binary.length; i++) bytes[i] = binary.charCodeAt(i);
  return bytes;
}

async function gunzip(text) {
  const stream = new Blob([bytesOfBase64(text)]).stream().pipeThrough(new DecompressionStream('gzip'));
  return new Uint8Array(await new Response(stream).arrayBuffer());
}

// Planar R, G, B float arrays of width * height each.
async function decodeImage(entry, pixelCount) {
  const bytes = await gunzip(entry.pixels);
  const count = pixelCount * 3;
  if (bytes.length !== 2 * count) throw new Error(`image ${entry.file}: ${bytes.length} bytes, expected ${2 * count}`);
  const values = new Float32Array(count);
  for (let i = 0; i < count; i++) values[i] = HALF_TO_FLOAT[(bytes[i] << 8) | bytes[count + i]];
  return values;
}

// The OCIO view baked by report/page_payload.cpp: trilinear in a LUT whose nodes are evenly
// spaced in stops (lutCoordinate there).
class DisplayLut {
  constructor(description, codes) {
    this.size = description.size;
    this.scale = (description.size - 1) / description.stops;
    this.offset = description.offset;
    this.codes = codes;
  }
  coordinate(linear) {
    if (!(linear > 0)) return 0;
    return Math.min(this.size - 1, Math.log2(linear / this.offset + 1) * this.scale);
  }
  // Into out[0..2]: display codes 0..255 of one linear colour.
  apply(r, g, b, out) {
    const n = this.size, codes = this.codes;
    const cr = this.coordinate(r), cg = this.coordinate(g), cb = this.coordinate(b);
    const ir = Math.min(cr | 0, n - 2), ig = Math.min(cg | 0, n - 2), ib = Math.min(cb | 0, n - 2);
    const fr = cr - ir, fg = cg - ig, fb = cb - ib;
    out[0] = out[1] = out[2] = 0;
    for (let corner = 0; corner < 8; corner++) {
      const sr = corner & 1, sg = (corner >> 1) & 1, sb = (corner >> 2) & 1;
      const weight = (sr ? fr : 1 - fr) * (sg ? fg : 1 - fg) * (sb ? fb : 1 - fb);
      if (weight === 0) continue;
      const node = 3 * ((ib + sb) * n * n + (ig + sg) * n + (ir + sr));
      out[0] += weight * codes[node];
      out[1] += weight * codes[node + 1];
      out[2] += weight * codes[node + 2];
    }
  }
}

// Every `step`-th pixel of a planar float image into ImageData, through `toRgb(index, out)`.
function paint(width, height, step, toRgb) {
  const w = Math.ceil(width / step), h = Math.ceil(height / step);
  const image = new ImageData(w, h);
  const rgb = [0, 0, 0];
  for (let y = 0; y < h; y++)
    for (let x = 0; x < w; x++) {
      toRgb(y * step * width + x * step, rgb);
      const at = 4 * (y * w + x);
      image.data[at] = rgb[0];
      image.data[at + 1] = rgb[1];
      image.data[at + 2] = rgb[2];
      image.data[at + 3] = 255;
    }
  return image;
}

function displayImage(planes, width, height, lut, exposure, step) {
  const scale = 2 ** exposure, count = width * height;
  return paint(width, height, step, (i, out) =>
    lut.apply(planes[i] * scale, planes[count + i] * scale, planes[2 * count + i] * scale, out));
}

// Per pixel: the mean over R, G, B of (a - b)^2 / (b^2 + epsilon), the relative squared error
// whose mean over the image is the relative MSE of `twopass compare`.
function relativeError(a, b, count, epsilon) {
  const error = new Float32Array(count);
  for (let i = 0; i < count; i++) {
    let sum = 0;
    for (let c = 0; c < 3; c++) {
      const d = a[c * count + i] - b[c * count + i], r = b[c * count + i];
      sum += d * d / (r * r + epsilon);
    }
    error[i] = sum / 3;
  }
  return error;
}

function errorColour(value, out) {
  const t = Number.isFinite(value) ? Math.min(1, Math.max(0, (Math.log10(value) + ERROR_DECADES) / ERROR_DECADES))
    : (Number.isNaN(value) ? 0 : 1);
  const position = t * (ERROR_COLOURS.length - 1), k = Math.min(position | 0, ERROR_COLOURS.length - 2);
  const f = position - k;
  for (let c = 0; c < 3; c++) out[c] = ERROR_COLOURS[k][c] * (1 - f) + ERROR_COLOURS[k + 1][c] * f;
}

function element(tag, properties = {}, children = []) {
  const node = document.createElement(tag);
  Object.assign(node, properties);
  for (const child of children) node.append(child);
  return node;
}

function formatNumber(value, digits = 3) {
  if (value === null || value === undefined) return 'n/a';
  return Math.abs(value) >= 1e-3 && Math.abs(value) < 1e4 ? value.toPrecision(digits) : value.toExponential(digits - 1);
}

function formatSeconds(text) {
  const seconds = Number(text);
  if (!Number.isFinite(seconds)) return null;
  return seconds < 60 ? `${seconds.toFixed(seconds < 10 ? 2 : 1)} s` : `${Math.floor(seconds / 60)} min ${Math.round(seconds % 60)} s`;
}

class ComparisonPage {
  constructor(data, lut, frames) {
    this.data = data;
    this.lut = lut;
    this.frames = frames;  // per frame: [{entry, planes}]
    this.width = data.width;
    this.height = data.height;
    this.hasReference = frames[0].some(image => image.entry.role === 'reference');
    this.frameIndex = 0;
    this.exposure = 0;
    this.split = 50;
    // The image the error panel shows: the last one before the reference (usually final).
    this.errorOf = Math.max(0, frames[0].length - (this.hasReference ? 2 : 1));
    // Left the first image (the first pass), right the last before the reference (final).
    this.left = '0';
    this.right = String(this.errorOf);
    if (this.right === this.left && this.hasReference) this.right = 'error';
    this.cache = new Map();
  }

  // The panels of the current frame: every image, then the error (with a reference).
  panelIds() {
    const ids = this.frames[this.frameIndex].map((_, k) => String(k));
    if (this.hasReference) ids.push('error');
    return ids;
  }
  labelOf(id) {
    if (id !== 'error') return this.frames[this.frameIndex][Number(id)].entry.label;
    return `error of ${this.frames[this.frameIndex][this.errorOf].entry.label}`;
  }

  // The displayed ImageData of a panel (full size, or every step-th pixel for thumbnails).
  imageOf(frameIndex, id, step = 1) {
    const key = `${frameIndex}/${id}/${step}/${id === 'error' ? this.errorOf : this.exposure}`;
    if (this.cache.has(key)) return this.cache.get(key);
    const images = this.frames[frameIndex], count = this.width * this.height;
    let image;
    if (id === 'error') {
      const reference = images[images.length - 1].planes;
      const error = relativeError(images[this.errorOf].planes, reference, count, this.data.relativeMseEpsilon);
      image = paint(this.width, this.height, step, (i, out) => errorColour(error[i], out));
    } else {
      image = displayImage(images[Number(id)].planes, this.width, this.height, this.lut, this.exposure, step);
    }
    if (this.cache.size > 400) this.cache.clear();
    this.cache.set(key, image);
    return image;
  }

  build() {
    const title = this.data.title || 'twopass comparison';
    document.getElementById('title').textContent = title;
    document.getElementById('view-name').textContent = `view: ${this.data.view}`;
    const frameCount = this.frames.length;
    document.getElementById('subtitle').textContent = `${this.width} x ${this.height}` +
      (frameCount > 1 ? `, ${frameCount} frames` : '') +
      (this.hasReference ? ', errors against the reference' : ', no reference given');
    this.viewer = document.getElementById('viewer');
    this.viewer.width = this.width;
    this.viewer.height = this.height;
    // Twice the image size at most: big enough to see noise, small enough to see the panels too.
    document.querySelector('.viewer').style.setProperty('--viewer-width', `${2 * this.width}px`);

    const exposure = document.getElementById('exposure');
    exposure.addEventListener('input', () => this.setExposure(Number(exposure.value)));
    document.getElementById('exposure-reset').addEventListener('click', () => {
      exposure.value = '0';
      this.setExposure(0);
    });
    const split = document.getElementById('split');
    split.addEventListener('input', () => this.setSplit(Number(split.value)));
    this.viewer.addEventListener('pointermove', event => {
      if (event.buttons !== 1) return;
      const box = this.viewer.getBoundingClientRect();
      split.value = String(100 * (event.clientX - box.left) / box.width);
      this.setSplit(Number(split.value));
    });
    document.getElementById('flip').addEventListener('click', () => this.flip());
    for (const side of ['left', 'right'])
      document.getElementById(side).addEventListener('change', event => {
        this[side] = event.target.value;
        this.render();
      });
    document.addEventListener('keydown', event => {
      if (event.target instanceof HTMLSelectElement || event.target instanceof HTMLInputElement) return;
      if (event.key === 'f' || event.key === 'F') this.flip();
      if (event.key === 'ArrowRight') this.selectFrame(Math.min(frameCount - 1, this.frameIndex + 1));
      if (event.key === 'ArrowLeft') this.selectFrame(Math.max(0, this.frameIndex - 1));
    });
    if (this.hasReference) this.buildLegend();
    if (frameCount > 1) this.buildStrip();
    this.render();
  }

  buildLegend() {
    const legend = document.getElementById('legend');
    legend.hidden = false;
    const bar = document.getElementById('legend-bar'), context = bar.getContext('2d');
    const strip = new ImageData(bar.width, bar.height), rgb = [0, 0, 0];
    for (let x = 0; x < bar.width; x++) {
      errorColour(10 ** (ERROR_DECADES * (x / (bar.width - 1)) - ERROR_DECADES), rgb);
      for (let y = 0; y < bar.height; y++) strip.data.set([rgb[0], rgb[1], rgb[2], 255], 4 * (y * bar.width + x));
    }
    context.putImageData(strip, 0, 0);
    document.getElementById('legend-text').textContent =
      `error panel: per pixel (a - b)\u00b2 / (b\u00b2 + ${this.data.relativeMseEpsilon}), mean of R, G, B, ` +
      'against the reference; its image mean is the relative MSE. It does not depend on the exposure.';
  }

  buildStrip() {
    document.getElementById('strip').hidden = false;
    const column = this.errorOf;
    const holder = document.getElementById('strip-frames');
    this.stripCanvases = this.frames.map((images, index) => {
      const canvas = element('canvas');
      const number = this.data.frames[index].number;
      const stats = images[column].entry.stats;
      const caption = element('div', {textContent: `frame ${number ?? index + 1}` +
        (stats ? ` \u00b7 ${formatNumber(stats.relativeMse, 2)}` : '')});
      const frame = element('div', {className: 'frame', title: images[column].entry.file}, [canvas, caption]);
      frame.dataset.frame = String(index);
      frame.addEventListener('click', () => this.selectFrame(index));
      holder.append(frame);
      return canvas;
    });
  }

  setExposure(stops) {
    this.exposure = stops;
    document.getElementById('exposure-value').textContent = `${stops >= 0 ? '+' : ''}${stops.toFixed(1)} EV`;
    this.render();
  }
  setSplit(percent) {
    this.split = Math.min(100, Math.max(0, percent));
    this.drawViewer();
  }
  flip() {
    const split = document.getElementById('split');
    this.setSplit(this.split >= 50 ? 0 : 100);
    split.value = String(this.split);
  }
  selectFrame(index) {
    this.frameIndex = index;
    this.render();
  }

  fillSelect(select, chosen) {
    select.replaceChildren(...this.panelIds().map(id => element('option', {value: id, textContent: this.labelOf(id)})));
    select.value = chosen;
  }

  drawViewer() {
    const left = this.imageOf(this.frameIndex, this.left), right = this.imageOf(this.frameIndex, this.right);
    const shown = new ImageData(this.width, this.height);
    const splitX = Math.round(this.width * this.split / 100);
    for (let y = 0; y < this.height; y++) {
      const row = 4 * y * this.width;
      shown.data.set(left.data.subarray(row, row + 4 * splitX), row);
      shown.data.set(right.data.subarray(row + 4 * splitX, row + 4 * this.width), row + 4 * splitX);
      if (splitX > 0 && splitX < this.width) shown.data.set([255, 255, 255, 255], row + 4 * splitX);
    }
    this.viewer.getContext('2d').putImageData(shown, 0, 0);
    document.getElementById('left-label').textContent = `\u25c0 ${this.labelOf(this.left)}`;
    document.getElementById('right-label').textContent = `${this.labelOf(this.right)} \u25b6`;
    document.getElementById('left-label').hidden = splitX === 0;
    document.getElementById('right-label').hidden = splitX === this.width;
  }

  caption(id) {
    const parts = [element('div', {className: 'label', textContent: this.labelOf(id)})];
    const line = (...items) => parts.push(element('div', {className: 'stats'}, items));
    const value = (name, text) => [`${name} `, element('b', {textContent: text}), '  '];
    if (id === 'error') {
      const select = element('select', {title: 'the image whose error is shown'});
      this.frames[this.frameIndex].forEach((image, k) => {
        if (image.entry.role !== 'reference') select.append(element('option', {value: String(k), textContent: image.entry.label}));
      });
      select.value = String(this.errorOf);
      select.addEventListener('change', () => {
        this.errorOf = Number(select.value);
        this.render();
      });
      line('of ', select, ' against the reference');
      return parts;
    }
    const entry = this.frames[this.frameIndex][Number(id)].entry, meta = entry.metadata;
    line(...value('spp', meta.spp ?? '?'), ...value('time', formatSeconds(meta.renderSeconds) ?? '?'),
      ...value('seed', meta.seed ?? '?'));
    if (entry.stats)
      line(...value('rel. MSE', formatNumber(entry.stats.relativeMse)),
        ...value('bias', entry.stats.meanRelativeBias === null ? 'n/a'
          : `${entry.stats.meanRelativeBias >= 0 ? '+' : ''}${(100 * entry.stats.meanRelativeBias).toFixed(2)}%`));
    else if (entry.role === 'reference') line(`method ${meta.method ?? '?'}: what the others are measured against`);
    parts.push(element('div', {className: 'stats', textContent: entry.file.split('/').pop(), title: entry.file}));
    return parts;
  }

  render() {
    const ids = this.panelIds();
    if (!ids.includes(this.left)) this.left = ids[0];
    if (!ids.includes(this.right)) this.right = ids[ids.length - 1];
    this.fillSelect(document.getElementById('left'), this.left);
    this.fillSelect(document.getElementById('right'), this.right);
    const panels = document.getElementById('panels');
    panels.replaceChildren(...ids.map(id => {
      const canvas = element('canvas', {width: this.width, height: this.height, title: 'show on the right (shift: left)'});
      canvas.getContext('2d').putImageData(this.imageOf(this.frameIndex, id), 0, 0);
      canvas.addEventListener('click', event => {
        this[event.shiftKey ? 'left' : 'right'] = id;
        this.render();
      });
      const figure = element('figure', {}, [canvas, element('figcaption', {}, this.caption(id))]);
      figure.dataset.panel = id;
      if (id === this.left) figure.classList.add('shown-left');
      if (id === this.right) figure.classList.add('shown-right');
      return figure;
    }));
    this.drawViewer();
    if (this.stripCanvases) this.drawStrip();
  }

  drawStrip() {
    document.getElementById('strip-note').textContent =
      `(${this.frames[this.frameIndex][this.errorOf].entry.label}; click one, or the arrow keys)`;
    const step = Math.max(1, Math.floor(this.width / 112));
    this.stripCanvases.forEach((canvas, index) => {
      const image = this.imageOf(index, String(this.errorOf), step);
      canvas.width = image.width;
      canvas.height = image.height;
      canvas.getContext('2d').putImageData(image, 0, 0);
      canvas.parentElement.classList.toggle('current', index === this.frameIndex);
      if (index === this.frameIndex) canvas.parentElement.scrollIntoView({block: 'nearest', inline: 'nearest'});
    });
  }
}

async function main() {
  const data = JSON.parse(document.getElementById('page-data').textContent);
  const pixelCount = data.width * data.height;
  const lut = new DisplayLut(data.lut, await gunzip(data.lut.codes));
  const frames = await Promise.all(data.frames.map(frame => Promise.all(frame.images.map(async entry =>
    ({entry, planes: await decodeImage(entry, pixelCount)})))));
  const page = new ComparisonPage(data, lut, frames);
  page.build();
  window.twopassPage = page;  // for a look from the browser's console
  document.body.dataset.ready = 'true';
}

main().catch(error => {
  const failure = document.getElementById('failure');
  failure.hidden = false;
  failure.textContent = `The page could not be shown: ${error.message}`;
  console.error(error);
});
