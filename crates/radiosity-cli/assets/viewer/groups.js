// The light-group panel: one dimmer (0 to 4) and one colour per group. It only edits the
// weights and colours; the caller mixes (mix.js) and redraws.
export function buildGroupsPanel(container, groups, state, onChange) {
  container.replaceChildren();
  const rows = groups.map((g, k) => {
    const row = document.createElement('div');
    row.className = 'group';
    const label = document.createElement('label');
    const dimmer = Object.assign(document.createElement('input'),
      { type: 'range', min: '0', max: '4', step: '0.01', value: String(state.weights[k]) });
    dimmer.dataset.group = String(k);
    const value = document.createElement('output');
    const colour = Object.assign(document.createElement('input'), { type: 'color' });
    const show = () => {
      value.textContent = `×${state.weights[k].toFixed(2)}`;
      dimmer.value = String(state.weights[k]);
      colour.value = toHex(state.colours[k]);
    };
    dimmer.addEventListener('input', () => { state.weights[k] = Number(dimmer.value); show(); onChange(); });
    colour.addEventListener('input', () => { state.colours[k] = fromHex(colour.value); show(); onChange(); });
    label.append(`${g.name} `, dimmer, ' ', value, ' ', colour);
    row.append(label);
    if (g.emitters.length) {
      const note = document.createElement('div');
      note.className = 'note';
      note.textContent = `emitters: ${g.emitters.join(', ')}`;
      row.append(note);
    }
    container.append(row);
    show();
    return show;
  });
  return () => rows.forEach((show) => show());
}

// The colour input is 8-bit sRGB; the mix uses the colour as a linear multiplier per channel,
// so white (the default) is exactly 1 and a picked colour is decoded to linear.
const decode = (v) => (v <= 0.04045 ? v / 12.92 : ((v + 0.055) / 1.055) ** 2.4);
const encode = (x) => (x <= 0.0031308 ? 12.92 * x : 1.055 * x ** (1 / 2.4) - 0.055);

function fromHex(hex) {
  return [1, 3, 5].map((i) => decode(parseInt(hex.slice(i, i + 2), 16) / 255));
}

function toHex(colour) {
  return `#${colour.map((c) => Math.round(255 * encode(Math.min(Math.max(c, 0), 1)))
    .toString(16).padStart(2, '0')).join('')}`;
}
