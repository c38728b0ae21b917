// Calibration of `confidence` (issue 15): a reliability diagram as a table (per tenth of
// confidence: cables, mean confidence, share correct), the expected calibration error and
// the Brier score.

export interface Judged {
  confidence: number;
  correct: boolean;
}

export function reliabilityLines(judged: Judged[]): string[] {
  const bins = Array.from({ length: 10 }, () => ({ n: 0, conf: 0, right: 0 }));
  let brier = 0;
  for (const j of judged) {
    const b = bins[Math.min(9, Math.floor(j.confidence * 10))]!;
    b.n++;
    b.conf += j.confidence;
    b.right += j.correct ? 1 : 0;
    brier += (j.confidence - (j.correct ? 1 : 0)) ** 2;
  }
  const n = judged.length;
  let ece = 0;
  const lines = ['confidence   cables  mean conf.  correct   (reliability diagram)'];
  bins.forEach((b, i) => {
    if (!b.n) return;
    const [mc, acc] = [b.conf / b.n, b.right / b.n];
    ece += (b.n / n) * Math.abs(mc - acc);
    const bar = '#'.repeat(Math.round(acc * 20)).padEnd(20, '.');
    lines.push(`${(i / 10).toFixed(1)}–${((i + 1) / 10).toFixed(1)}  ${String(b.n).padStart(8)}  ${mc.toFixed(3).padStart(10)}  ${(100 * acc).toFixed(1).padStart(6)} %  ${bar}`);
  });
  lines.push(`expected calibration error ${ece.toFixed(3)}, Brier score ${(brier / Math.max(1, n)).toFixed(3)}, over ${n} cables`);
  return lines;
}
