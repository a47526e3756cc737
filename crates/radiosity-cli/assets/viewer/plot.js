// The convergence plot: log10 residual against shots, on a small canvas.
export function drawConvergence(canvas, frames) {
  const ctx = canvas.getContext('2d');
  const { width, height } = canvas;
  ctx.fillStyle = '#000';
  ctx.fillRect(0, 0, width, height);
  const points = frames.filter((f) => f.residual > 0 && Number.isFinite(f.residual));
  ctx.fillStyle = '#888';
  ctx.font = '10px sans-serif';
  if (points.length === 0) {
    ctx.fillText('no frames yet', 8, height / 2);
    return;
  }
  const maxShots = Math.max(1, ...points.map((f) => f.shots));
  const logs = points.map((f) => Math.log10(f.residual));
  let lo = Math.floor(Math.min(...logs));
  let hi = Math.ceil(Math.max(...logs));
  if (hi === lo) { hi += 1; lo -= 1; }
  const left = 34; const bottom = height - 14;
  const x = (s) => left + ((width - left - 6) * s) / maxShots;
  const y = (l) => 6 + ((bottom - 6) * (hi - l)) / (hi - lo);
  ctx.fillText(`1e${hi}`, 2, y(hi) + 4);
  ctx.fillText(`1e${lo}`, 2, y(lo));
  ctx.fillText(`${maxShots} shots`, width - 70, height - 2);
  ctx.fillText('residual', left + 4, 14);
  ctx.strokeStyle = '#444';
  ctx.strokeRect(left, 6, width - left - 6, bottom - 6);
  ctx.strokeStyle = '#6cf';
  ctx.beginPath();
  points.forEach((f, i) => {
    const px = x(f.shots); const py = y(logs[i]);
    if (i === 0) ctx.moveTo(px, py); else ctx.lineTo(px, py);
  });
  ctx.stroke();
}
