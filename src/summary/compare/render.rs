//! The comparison as a report: its tables, figures, text blocks and JSON.

use super::*;

impl Comparison {
    pub(super) fn values(&self, m: usize, output: &str) -> Vec<f64> {
        let member = &self.members[m];
        let k = member.results.outputs.iter().position(|o| o == output).expect("compared outputs are every folder's");
        values(&member.results, &member.summary.selection, k)
    }

    pub(super) fn figures(&self) -> Vec<Figure> {
        let mut out = Vec::new();
        for output in &self.outputs {
            let samples: Vec<(String, Vec<f64>)> =
                (0..self.members.len()).map(|m| (format!("uq: {}", self.members[m].label), self.values(m, output))).filter(|(_, v)| !v.is_empty()).collect();
            if samples.is_empty() {
                continue;
            }
            let (lo, hi) = samples.iter().flat_map(|(_, v)| v).fold((f64::INFINITY, f64::NEG_INFINITY), |(a, b), &v| (a.min(v), b.max(v)));
            let mut curves = Vec::new();
            let mut against = "";
            if let Some(spec) = self.members.iter().find_map(|m| m.summary.spec.as_ref().filter(|s| s.output == *output)) {
                let e = &spec.experiment;
                let (lo, hi) = (lo.min(e.mean - 4.0 * e.sd), hi.max(e.mean + 4.0 * e.sd));
                let exp = spec.experiment_distribution();
                curves.push(Series::new(&format!("experiment: {}", spec.assume.describe(e)), curve(lo, hi, |t| exp.cdf(t))));
                against = " against the experiment's assumed distribution";
                // The source study's own simulation columns, as the single-folder CDF draws them.
                for c in self.columns.iter().filter(|c| c.output == *output && c.source == "study") {
                    let (m, sd) = (c.mean.value, c.sd.value);
                    let z = |t: f64| crate::stats::normal::cdf((t - m) / sd);
                    curves.push(Series::new(&format!("study ({}): normal({m}, {sd})", c.reference), curve(lo, hi, z)));
                }
            }
            let cdf = CdfPlot { title: &format!("{output}: cumulative distributions"), x_label: output, samples, curves };
            out.push(Figure {
                file: format!("compare_cdf_{}.svg", slug(output)),
                caption: format!("Empirical CDFs of `{output}` of every folder compared{against}; the two-sample KS D is the largest vertical gap between two steps."),
                svg: cdf.render(),
            });
        }
        out
    }

    pub(super) fn blocks(&self, level: usize, figures: &[Figure], out: Option<&Path>) -> Vec<Block> {
        use Block::*;
        let pct = format!("{:.0} %", 100.0 * self.options.confidence);
        let mut doc = vec![Heading(level, format!("Comparison of {} results folders", self.members.len()))];
        let rows = self
            .members
            .iter()
            .map(|m| {
                let sel = &m.summary.selection;
                vec![format!("`{}`", m.label), format!("`{}`", m.results.dir.display()), sel.design.name().to_string(), format!("{} of {}", sel.n_used, sel.n_planned)]
            })
            .collect();
        doc.push(Table(strs(&["folder", "path", "design", "runs used"]), rows));
        doc.push(Paragraph(format!("Each folder is summarized on its own (its runs, its bootstrap seed); intervals are {pct} percentile bootstrap intervals, {} resamples.", self.options.bootstrap)));

        for output in &self.outputs {
            let cols: Vec<&Column> = self.columns.iter().filter(|c| c.output == *output).collect();
            doc.push(Heading(level + 1, format!("`{output}`: the table-2 layout")));
            let mut header = vec![String::new()];
            header.extend(cols.iter().map(|c| match c.source {
                "uq" => format!("uq: {}", c.reference),
                s => format!("{s} ({})", c.reference),
            }));
            let row = |name: &str, f: &dyn Fn(&Column) -> String| std::iter::once(name.to_string()).chain(cols.iter().map(|c| f(c))).collect::<Vec<_>>();
            let body = vec![
                row("n", &|c| c.n.map_or("-".into(), |n| n.to_string())),
                row("min", &|c| num(c.min)),
                row("max", &|c| num(c.max)),
                row("mean", &|c| with_interval(&c.mean)),
                row("sd", &|c| with_interval(&c.sd)),
            ];
            doc.push(Table(header, body));
        }

        let validated: Vec<&Member> = self.members.iter().filter(|m| m.summary.validation.is_some()).collect();
        if !validated.is_empty() {
            doc.push(Heading(level + 1, "Validation of each folder against the experiment".into()));
            let rows = validated
                .iter()
                .map(|m| {
                    let v = m.summary.validation.as_ref().expect("filtered");
                    vec![
                        format!("`{}`", m.label),
                        format!("`{}`", v.output),
                        v.n.to_string(),
                        format!("{} - {} = {}", num(v.s), num(v.d), num(v.e)),
                        with_interval(&v.mean_diff_sd),
                        with_interval(&v.variance_ratio),
                        with_interval(&v.area_metric),
                        num(v.u_val),
                    ]
                })
                .collect();
            doc.push(Table(strs(&["folder", "output", "runs", "E = S - D", "(S - D) / sd_D", "sd_S^2 / sd_D^2", "area metric", "u_val"]), rows));
            doc.push(Paragraph("Each row is that folder's own validation (its report has the details and the assumption made of the experiment's distribution).".into()));
        }

        doc.push(Heading(level + 1, "Two-sample comparisons".into()));
        doc.push(Paragraph(format!(
            "Kolmogorov-Smirnov: D = sup |F_a - F_b| of the two empirical CDFs and P(D >= d) under the null of one continuous distribution (exact by lattice paths for m n <= 10^4, else asymptotic with Stephens' correction). Mean difference b - a with a {pct} interval from a bootstrap resampling each folder on its own. Paired: run-by-run differences b - a over the runs ok in both, when the plans pair them."
        )));
        let rows = self
            .tests
            .iter()
            .map(|t| {
                let (a, b) = (&self.members[t.a].label, &self.members[t.b].label);
                let ks = t.ks.map_or(("-".into(), "-".into()), |k| (num(k.d), format!("{} ({})", num(k.p_value), if k.exact { "exact" } else { "asymptotic" })));
                let paired = t.paired.as_ref().map_or("not paired".to_string(), |p| format!("n {}: mean {}, sd {}", p.n, with_interval(&p.mean), num(p.sd.value)));
                vec![format!("`{}`", t.output), format!("a `{a}`, b `{b}`"), format!("{}, {}", t.n_a, t.n_b), ks.0, ks.1, with_interval(&t.mean_diff), paired]
            })
            .collect();
        doc.push(Table(strs(&["output", "folders", "n_a, n_b", "KS D", "p-value", "mean b - a", "paired differences b - a"]), rows));

        let nested: Vec<(&Member, &crate::summary::sensitivity::VarianceSplit)> =
            self.members.iter().flat_map(|m| m.summary.variance_split.iter().filter(|v| self.outputs.contains(&v.output)).map(move |v| (m, v))).collect();
        if !self.splits.is_empty() || !nested.is_empty() {
            doc.push(Heading(level + 1, "Variance split: placement against parameters".into()));
            let mut rows = Vec::new();
            for s in &self.splits {
                let (p, q) = (&self.members[s.placement].label, &self.members[s.parameters].label);
                let x = &s.split;
                let what = format!("`{p}` (placement only, n {}) and `{q}` (parameters at one placement, n {})", x.n_placement, x.n_parameters);
                rows.push(vec![format!("`{}`", s.output), "additive".into(), what.clone(), with_interval(&x.var_placement), with_interval(&x.var_parameters), with_interval(&x.additive_share)]);
                rows.push(vec![format!("`{}`", s.output), "re-randomised".into(), what, with_interval(&x.var_placement), with_interval(&x.net_var_parameters), with_interval(&x.net_share)]);
            }
            for (m, v) in &nested {
                rows.push(vec![
                    format!("`{}`", v.output),
                    v.method.to_string(),
                    format!("`{}` ({} parameter samples, {} runs)", m.label, v.n_samples, v.n_runs),
                    with_interval(&v.placement),
                    with_interval(&v.parameters),
                    with_interval(&v.parameter_fraction),
                ]);
            }
            doc.push(Table(strs(&["output", "estimator", "from", "placement variance", "parameter variance", "parameters' share"]), rows));
            if !self.splits.is_empty() {
                doc.push(Paragraph("From two one-factor folders, s2_a the variance of the placement-only folder and s2_b that of the parameter folder (one initial placement). Additive reading: assumes the output is placement effect plus parameter effect with no interaction, and that fixing the initial placement fixes its effect; then s2_a is the placement's variance, s2_b the parameters', and the parameters' share is s2_b / (s2_a + s2_b). Re-randomised reading: assumes the dynamics are chaotic, so a change of parameters alone re-randomises the heap as a new placement would and every run of the parameter folder carries the placement variance too (of the same size at every parameter sample); then the parameters' variance is max(0, s2_b - s2_a) and its share of s2_b is that over s2_b. Two such folders cannot tell the readings apart; the nested study (placements within parameter samples, one-way ANOVA) can, and its row is shown when it is compared.".into()));
            }
        }
        if !figures.is_empty() {
            doc.push(Heading(level + 1, "Comparison figures".into()));
            doc.extend((0..figures.len()).map(Figure));
        }
        if !self.notes.is_empty() {
            doc.push(Heading(level + 1, "Comparison notes".into()));
            doc.extend(self.notes.iter().map(|n| Paragraph(format!("- {n}"))));
        }
        let mut others: Vec<String> = self.members[1..].iter().map(|m| format!("--compare {}", m.results.dir.display())).collect();
        others.extend(out.map(|o| format!("--out {}", o.display())));
        doc.push(Paragraph(format!("Made by `uq summarize {} {}` ({}).", self.members[0].results.dir.display(), others.join(" "), crate::CODE_VERSION)));
        doc
    }

    pub(super) fn tables(&self) -> Result<Vec<(String, DataFrame)>> {
        let c = &self.columns;
        let layout = Table::default()
            .str("source", c.iter().map(|c| c.source.to_string()))
            .str("reference", c.iter().map(|c| c.reference.clone()))
            .str("output", c.iter().map(|c| c.output.clone()))
            .u64("n", c.iter().map(|c| c.n.unwrap_or(0)))
            .f64("min", c.iter().map(|c| c.min))
            .f64("max", c.iter().map(|c| c.max))
            .est("mean", c.iter().map(|c| &c.mean))
            .est("sd", c.iter().map(|c| &c.sd))
            .frame()?;
        let t = &self.tests;
        let none = Estimate { value: f64::NAN, lo: f64::NAN, hi: f64::NAN };
        let paired = |f: fn(&Paired) -> Estimate| t.iter().map(move |t| t.paired.as_ref().map_or(none, f)).collect::<Vec<_>>();
        let (pm, ps) = (paired(|p| p.mean), paired(|p| p.sd));
        let label = |i: usize| self.members[i].label.clone();
        let tests = Table::default()
            .str("output", t.iter().map(|t| t.output.clone()))
            .str("a", t.iter().map(|t| label(t.a)))
            .str("b", t.iter().map(|t| label(t.b)))
            .u64("n_a", t.iter().map(|t| t.n_a as u64))
            .u64("n_b", t.iter().map(|t| t.n_b as u64))
            .f64("ks_D", t.iter().map(|t| t.ks.map_or(f64::NAN, |k| k.d)))
            .f64("ks_p", t.iter().map(|t| t.ks.map_or(f64::NAN, |k| k.p_value)))
            .str("ks_p_method", t.iter().map(|t| t.ks.map_or("", |k| if k.exact { "exact" } else { "asymptotic" }).to_string()))
            .est("mean_diff", t.iter().map(|t| &t.mean_diff))
            .u64("n_paired", t.iter().map(|t| t.paired.as_ref().map_or(0, |p| p.n as u64)))
            .est("paired_mean", pm.iter())
            .est("paired_sd", ps.iter())
            .f64("paired_min", t.iter().map(|t| t.paired.as_ref().map_or(f64::NAN, |p| p.min)))
            .f64("paired_max", t.iter().map(|t| t.paired.as_ref().map_or(f64::NAN, |p| p.max)))
            .frame()?;
        let mut validation: Option<DataFrame> = None;
        for m in &self.members {
            let mut df = crate::summary::tables::validation(&m.summary)?;
            let folder = polars::prelude::Column::new("folder".into(), vec![m.label.clone(); df.height()]);
            df.insert_column(0, folder)?;
            validation = Some(match validation {
                None => df,
                Some(all) => all.vstack(&df)?,
            });
        }
        Ok(vec![
            ("comparison.parquet".into(), layout),
            ("comparison_tests.parquet".into(), tests),
            ("comparison_validation.parquet".into(), validation.expect("two folders at least")),
            ("comparison_variance.parquet".into(), self.variance_table()?),
        ])
    }

    /// One row per estimator: the two-folder splits (both readings), then each folder's own.
    pub(super) fn variance_table(&self) -> Result<DataFrame> {
        struct R {
            output: String,
            method: String,
            placement: String,
            parameters: String,
            var_placement: Estimate,
            var_parameters: Estimate,
            frac: Estimate,
        }
        let mut rows = Vec::new();
        for s in &self.splits {
            let (p, q) = (self.members[s.placement].label.clone(), self.members[s.parameters].label.clone());
            let x = &s.split;
            for (method, var, frac) in [("additive", x.var_parameters, x.additive_share), ("re-randomised", x.net_var_parameters, x.net_share)] {
                rows.push(R { output: s.output.clone(), method: method.into(), placement: p.clone(), parameters: q.clone(), var_placement: x.var_placement, var_parameters: var, frac });
            }
        }
        for m in &self.members {
            for v in m.summary.variance_split.iter().filter(|v| self.outputs.contains(&v.output)) {
                rows.push(R { output: v.output.clone(), method: v.method.into(), placement: m.label.clone(), parameters: m.label.clone(), var_placement: v.placement, var_parameters: v.parameters, frac: v.parameter_fraction });
            }
        }
        Table::default()
            .str("output", rows.iter().map(|r| r.output.clone()))
            .str("method", rows.iter().map(|r| r.method.clone()))
            .str("placement_folder", rows.iter().map(|r| r.placement.clone()))
            .str("parameters_folder", rows.iter().map(|r| r.parameters.clone()))
            .est("var_placement", rows.iter().map(|r| &r.var_placement))
            .est("var_parameters", rows.iter().map(|r| &r.var_parameters))
            .est("frac_parameters", rows.iter().map(|r| &r.frac))
            .frame()
    }

    pub(super) fn json(&self) -> Value {
        let est = |e: &Estimate| json!({ "value": e.value, "lo": e.lo, "hi": e.hi });
        let folders: Vec<Value> = self
            .members
            .iter()
            .map(|m| json!({ "label": m.label, "dir": m.results.dir.display().to_string(), "study": m.summary.study, "design": m.summary.selection.design.name(), "n_used": m.summary.selection.n_used, "n_runs": m.summary.selection.n_planned }))
            .collect();
        let columns: Vec<Value> = self
            .columns
            .iter()
            .map(|c| json!({ "source": c.source, "reference": c.reference, "output": c.output, "n": c.n, "min": c.min, "max": c.max, "mean": est(&c.mean), "sd": est(&c.sd) }))
            .collect();
        let tests: Vec<Value> = self
            .tests
            .iter()
            .map(|t| {
                json!({
                    "output": t.output, "a": self.members[t.a].label, "b": self.members[t.b].label, "n_a": t.n_a, "n_b": t.n_b,
                    "ks_D": t.ks.map(|k| k.d), "ks_p": t.ks.map(|k| k.p_value), "ks_exact": t.ks.map(|k| k.exact),
                    "mean_diff": est(&t.mean_diff),
                    "paired": t.paired.as_ref().map(|p| json!({ "n": p.n, "mean": est(&p.mean), "sd": est(&p.sd), "min": p.min, "max": p.max })),
                })
            })
            .collect();
        let splits: Vec<Value> = self
            .splits
            .iter()
            .map(|s| {
                let x = &s.split;
                json!({
                    "output": s.output, "placement_folder": self.members[s.placement].label, "parameters_folder": self.members[s.parameters].label,
                    "n_placement": x.n_placement, "n_parameters": x.n_parameters,
                    "var_placement": est(&x.var_placement), "var_parameters": est(&x.var_parameters),
                    "additive_share": est(&x.additive_share), "net_var_parameters": est(&x.net_var_parameters), "net_share": est(&x.net_share),
                    "truncated": x.truncated,
                })
            })
            .collect();
        json!({ "folders": folders, "outputs": self.outputs, "table2": columns, "tests": tests, "variance_split": splits, "notes": self.notes })
    }
}
