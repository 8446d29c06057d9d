//! Folding the batch normalisations that follow the detector's depthwise convolutions into
//! the convolutions' weights, in the TensorFlow graph, before tract sees it.
//!
//! tract folds a batch norm into a 1×1 convolution (it becomes the matrix product's
//! epilogue) but not into a depthwise convolution: there it stays a separate
//! multiply-add pass over the whole feature map after the convolution, and on two layers
//! of this graph even two separate passes (measured with the `model_profile` bench: about
//! a tenth of the network's time). A frozen graph's batch norm has constant parameters,
//! so `y = γ·(conv(x, W) − μ)/√(σ² + ε) + β` is `conv(x, W·k) + (β − μ·k)` with
//! `k = γ/√(σ² + ε)` per output channel: the weights are scaled once here and the batch
//! norm becomes a `BiasAdd`, which tract adds inside the convolution.

use std::collections::HashMap;

use tract_tensorflow::prelude::*;
use tract_tensorflow::tfpb::tensorflow::{AttrValue, DataType, GraphDef, NodeDef, TensorProto};

/// The node an input string refers to (`name`, `name:slot`; control inputs excluded).
fn source(input: &str) -> &str {
    input.split(':').next().unwrap_or(input)
}

/// Follows `Identity` nodes (the `…/read` of frozen variables) back to their source.
fn resolve<'a>(nodes: &'a HashMap<&str, &NodeDef>, mut name: &'a str) -> Option<&'a NodeDef> {
    for _ in 0..8 {
        let node = nodes.get(name)?;
        if node.op != "Identity" {
            return Some(node);
        }
        name = source(node.input.first()?);
    }
    None
}

/// The value of a `Const` node as an f32 tensor.
fn const_f32(node: &NodeDef) -> Option<Tensor> {
    (node.op == "Const")
        .then(|| node.get_attr_tensor("value").ok())
        .flatten()
        .filter(|t| t.datum_type() == f32::datum_type())
}

/// A new `Const` node holding `tensor`.
fn const_node(name: String, tensor: &Tensor) -> TractResult<NodeDef> {
    let proto = TensorProto::try_from(tensor)?;
    let mut node = NodeDef {
        name,
        op: "Const".into(),
        ..NodeDef::default()
    };
    node.attr.insert("dtype".into(), DataType::DtFloat.into());
    node.attr.insert("value".into(), AttrValue::from(proto));
    Ok(node)
}

/// One planned fold: the batch-norm node (by index) and the new weights and bias.
struct Fold {
    bn_index: usize,
    conv_index: usize,
    weights: Tensor,
    bias: Tensor,
}

/// Plans the fold of the batch norm at `bn_index`, if it follows a depthwise convolution
/// with constant weights that nothing else reads, and all its parameters are constants.
fn plan_fold(
    graph: &GraphDef,
    by_name: &HashMap<&str, &NodeDef>,
    index_of: &HashMap<&str, usize>,
    consumers: &HashMap<&str, usize>,
    bn_index: usize,
) -> Option<Fold> {
    let bn = graph.node.get(bn_index)?;
    if bn.op != "FusedBatchNorm" || bn.input.len() < 5 {
        return None;
    }
    let conv_name = source(&bn.input[0]);
    let conv = by_name.get(conv_name)?;
    // The convolution's output must feed the batch norm only, or folding would change
    // what its other readers see.
    if conv.op != "DepthwiseConv2dNative" || consumers.get(conv_name) != Some(&1) {
        return None;
    }
    let weights = const_f32(resolve(by_name, source(conv.input.get(1)?))?)?;
    let param = |i: usize| -> Option<Vec<f32>> {
        let t = const_f32(resolve(by_name, source(bn.input.get(i)?))?)?;
        Some(
            t.to_plain_array_view::<f32>()
                .ok()?
                .iter()
                .copied()
                .collect(),
        )
    };
    let (gamma, beta, mean, var) = (param(1)?, param(2)?, param(3)?, param(4)?);
    let epsilon = bn.get_attr_float::<f32>("epsilon").ok()?;
    // Depthwise weights are [kh, kw, in_channels, multiplier]; output channel
    // c·multiplier + m.
    let shape = weights.shape().to_vec();
    let [kh, kw, channels, multiplier] = shape[..] else {
        return None;
    };
    let outputs = channels * multiplier;
    if [&gamma, &beta, &mean, &var]
        .iter()
        .any(|v| v.len() != outputs)
    {
        return None;
    }
    let k: Vec<f32> = gamma
        .iter()
        .zip(&var)
        .map(|(g, v)| g / (v + epsilon).sqrt())
        .collect();
    if k.iter().any(|x| !x.is_finite()) {
        return None;
    }
    let mut w: Vec<f32> = weights
        .to_plain_array_view::<f32>()
        .ok()?
        .iter()
        .copied()
        .collect();
    for (i, value) in w.iter_mut().enumerate() {
        *value *= k[i % outputs];
    }
    let bias: Vec<f32> = (0..outputs).map(|c| beta[c] - mean[c] * k[c]).collect();
    Some(Fold {
        bn_index,
        conv_index: *index_of.get(conv_name)?,
        weights: tract_ndarray::Array4::from_shape_vec((kh, kw, channels, multiplier), w)
            .ok()?
            .into(),
        bias: tract_ndarray::Array1::from_vec(bias).into(),
    })
}

/// Folds every foldable batch norm after a depthwise convolution; returns how many.
pub fn fold_depthwise_batch_norms(graph: &mut GraphDef) -> TractResult<usize> {
    let folds: Vec<Fold> = {
        let by_name: HashMap<&str, &NodeDef> =
            graph.node.iter().map(|n| (n.name.as_str(), n)).collect();
        let index_of: HashMap<&str, usize> = graph
            .node
            .iter()
            .enumerate()
            .map(|(i, n)| (n.name.as_str(), i))
            .collect();
        let mut consumers: HashMap<&str, usize> = HashMap::new();
        for node in &graph.node {
            for input in node.input.iter().filter(|i| !i.starts_with('^')) {
                *consumers.entry(source(input)).or_default() += 1;
            }
        }
        (0..graph.node.len())
            .filter_map(|i| plan_fold(graph, &by_name, &index_of, &consumers, i))
            .collect()
    };
    let mut added = Vec::with_capacity(2 * folds.len());
    for fold in &folds {
        let conv_name = graph.node[fold.conv_index].name.clone();
        let weights_name = format!("{conv_name}/folded_weights");
        added.push(const_node(weights_name.clone(), &fold.weights)?);
        if let Some(slot) = graph.node[fold.conv_index].input.get_mut(1) {
            *slot = weights_name;
        }
        let bn = &mut graph.node[fold.bn_index];
        let bias_name = format!("{}/folded_bias", bn.name);
        added.push(const_node(bias_name.clone(), &fold.bias)?);
        // Same name, so every reader of the batch norm's output now reads the sum.
        bn.op = "BiasAdd".into();
        bn.input = vec![conv_name, bias_name];
        bn.attr.clear();
        bn.attr.insert("T".into(), DataType::DtFloat.into());
        bn.attr.insert("data_format".into(), "NHWC".into());
    }
    graph.node.extend(added);
    Ok(folds.len())
}

#[cfg(test)]
mod tests {
    use super::*;

    fn node(name: &str, op: &str, inputs: &[&str]) -> NodeDef {
        NodeDef {
            name: name.into(),
            op: op.into(),
            input: inputs.iter().map(|s| s.to_string()).collect(),
            ..NodeDef::default()
        }
    }

    fn constant(name: &str, shape: &[usize], values: Vec<f32>) -> NodeDef {
        let t = tract_ndarray::ArrayD::from_shape_vec(shape.to_vec(), values).unwrap();
        const_node(name.into(), &t.into()).unwrap()
    }

    fn values(graph: &GraphDef, name: &str) -> Vec<f32> {
        let n = graph.node.iter().find(|n| n.name == name).unwrap();
        let t = n.get_attr_tensor("value").unwrap();
        t.to_plain_array_view::<f32>()
            .unwrap()
            .iter()
            .copied()
            .collect()
    }

    /// x → depthwise (3×3, 2 channels, multiplier 1, weights through an Identity) → batch norm.
    fn small_graph() -> GraphDef {
        let weights: Vec<f32> = (0..18).map(|i| i as f32 * 0.1 - 0.5).collect();
        let mut bn = node(
            "bn",
            "FusedBatchNorm",
            &["dw", "gamma", "beta", "mean", "var"],
        );
        bn.attr.insert("epsilon".into(), 0.25f32.into());
        GraphDef {
            node: vec![
                node("x", "Placeholder", &[]),
                constant("w", &[3, 3, 2, 1], weights),
                node("w/read", "Identity", &["w"]),
                node("dw", "DepthwiseConv2dNative", &["x", "w/read"]),
                constant("gamma", &[2], vec![2.0, -1.0]),
                constant("beta", &[2], vec![0.5, 1.0]),
                constant("mean", &[2], vec![1.0, -2.0]),
                constant("var", &[2], vec![3.75, 0.75]),
                bn,
                node("relu", "Relu6", &["bn"]),
            ],
            ..GraphDef::default()
        }
    }

    #[test]
    fn a_batch_norm_after_a_depthwise_convolution_becomes_scaled_weights_and_a_bias() {
        let mut graph = small_graph();
        assert_eq!(fold_depthwise_batch_norms(&mut graph).unwrap(), 1);
        // k = γ/√(σ² + ε) = 2/√4 = 1 and −1/√1 = −1.
        let folded = values(&graph, "dw/folded_weights");
        for (i, w) in folded.iter().enumerate() {
            let original = i as f32 * 0.1 - 0.5;
            let k = if i % 2 == 0 { 1.0 } else { -1.0 };
            assert!((w - original * k).abs() < 1e-6, "weight {i}: {w}");
        }
        // bias = β − μ·k = 0.5 − 1 = −0.5 and 1 − (−2)(−1) = −1.
        assert_eq!(values(&graph, "bn/folded_bias"), vec![-0.5, -1.0]);
        let dw = graph.node.iter().find(|n| n.name == "dw").unwrap();
        assert_eq!(dw.input, vec!["x", "dw/folded_weights"]);
        let bn = graph.node.iter().find(|n| n.name == "bn").unwrap();
        assert_eq!(bn.op, "BiasAdd");
        assert_eq!(bn.input, vec!["dw", "bn/folded_bias"]);
        // The reader of the batch norm still reads the node of that name.
        let relu = graph.node.iter().find(|n| n.name == "relu").unwrap();
        assert_eq!(relu.input, vec!["bn"]);
    }

    #[test]
    fn a_convolution_read_by_others_or_a_non_constant_parameter_is_left_alone() {
        let mut shared = small_graph();
        shared.node.push(node("spy", "Identity", &["dw"]));
        assert_eq!(fold_depthwise_batch_norms(&mut shared).unwrap(), 0);
        assert!(shared.node.iter().any(|n| n.op == "FusedBatchNorm"));

        let mut variable = small_graph();
        for n in &mut variable.node {
            if n.name == "var" {
                *n = node("var", "Placeholder", &[]);
            }
        }
        assert_eq!(fold_depthwise_batch_norms(&mut variable).unwrap(), 0);
    }

    #[test]
    fn every_depthwise_batch_norm_of_the_detector_is_folded() {
        crate::models::ensure_models().unwrap();
        let file = crate::models::model_path(crate::models::DETECTOR_FILE).unwrap();
        let tf = tract_tensorflow::tensorflow();
        let mut graph = tf.proto_model_for_path(&file).unwrap();
        let depthwise = graph
            .node
            .iter()
            .filter(|n| n.op == "DepthwiseConv2dNative")
            .count();
        assert_eq!(depthwise, 33);
        assert_eq!(fold_depthwise_batch_norms(&mut graph).unwrap(), 33);
        let by_name: HashMap<&str, &NodeDef> =
            graph.node.iter().map(|n| (n.name.as_str(), n)).collect();
        for n in graph.node.iter().filter(|n| n.op == "FusedBatchNorm") {
            let input = by_name[source(&n.input[0])];
            assert_ne!(input.op, "DepthwiseConv2dNative", "{} left", n.name);
        }
    }
}
