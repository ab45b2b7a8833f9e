#!/usr/bin/env python3
"""An example target detector for ART-VS's ROI mode: the JSON lines protocol of docs/detector-protocol.md, no model.

ART-VS starts this program, writes one request line per frame on its stdin and reads one answer line per request
from its stdout. Put your model where the two "YOUR MODEL" markers are (LangSAM, SAM3, Grounding DINO, ...). As it
stands it answers a fixed box (or nothing), so the loop can be tried without a model:

  scripts/detector-example.py --box 100,80,200,150 [--score 0.9] [--name NAME]
  ARTVS_EXAMPLE_BOX=100,80,200,150 scripts/detector-example.py

By hand: echo '{"id": 1, "image": "/abs/frame.png", "prompt": "red mug"}' | scripts/detector-example.py --box 1,2,3,4

Python 3 standard library only. Rules of the protocol: stdout carries protocol lines only (log to stderr), one line
per message, flushed; every request gets exactly one answer with its id, in order.
"""
import argparse
import json
import os
import sys


def parse_box(text):
    try:
        box = [float(v) for v in text.split(",")]
    except ValueError:
        box = []
    if len(box) != 4 or box[2] <= 0 or box[3] <= 0:
        raise argparse.ArgumentTypeError(f"a box is x,y,w,h with positive w and h, got {text!r}")
    return box


def load_model(args):
    """Loads the model once, before the ready line (ART-VS waits for it up to its startup timeout, 30 s by default)."""
    # >>> YOUR MODEL: load it here, for example
    #   from lang_sam import LangSAM
    #   return LangSAM()
    return None


def detect(model, image_path, prompt, args):
    """The target in the frame at `image_path`: a list of {"box": [x, y, w, h] (full-frame pixels), "score" (in
    [0, 1]), optionally "mask": the path of an 8-bit PNG of the frame's size, non-zero on the target}, best first."""
    # >>> YOUR MODEL: call it here. A sketch for LangSAM (check the API of your version):
    #   from PIL import Image
    #   image = Image.open(image_path).convert("RGB")
    #   result = model.predict([image], [prompt])[0]
    #   detections = []
    #   for k, ((x0, y0, x1, y1), score, mask) in enumerate(zip(result["boxes"], result["scores"], result["masks"])):
    #       mask_path = os.path.join(os.path.dirname(image_path), f"mask-{k}.png")  # ART-VS removes it after reading
    #       Image.fromarray((mask > 0).astype("uint8") * 255).save(mask_path)
    #       detections.append({"box": [x0, y0, x1 - x0, y1 - y0], "score": float(score), "mask": mask_path})
    #   return sorted(detections, key=lambda d: -d["score"])
    if args.box is None:
        return []
    return [{"box": args.box, "score": args.score}]


def main():
    parser = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    parser.add_argument("--box", type=parse_box,
                        help="the fixed box to answer, x,y,w,h (default: $ARTVS_EXAMPLE_BOX, else no detection)")
    parser.add_argument("--score", type=float, default=1.0, help="score of the fixed box, in [0, 1]")
    parser.add_argument("--name", default="detector-example", help="the name in the ready line")
    args = parser.parse_args()
    if args.box is None and os.environ.get("ARTVS_EXAMPLE_BOX"):
        try:
            args.box = parse_box(os.environ["ARTVS_EXAMPLE_BOX"])
        except argparse.ArgumentTypeError as e:
            parser.error(f"ARTVS_EXAMPLE_BOX: {e}")
    if not 0 <= args.score <= 1:
        parser.error("--score must lie in [0, 1]")

    # The protocol keeps its own copy of stdout; fd 1 then points at stderr, so that whatever a library prints (C
    # code included) cannot corrupt the protocol.
    protocol = os.fdopen(os.dup(sys.stdout.fileno()), "w", encoding="utf-8")
    os.dup2(sys.stderr.fileno(), sys.stdout.fileno())

    def send(message):
        protocol.write(json.dumps(message) + "\n")
        protocol.flush()

    model = load_model(args)
    send({"ready": True, "name": args.name})
    for line in sys.stdin:
        if not line.strip():
            continue
        try:
            request = json.loads(line)
        except ValueError as e:
            send({"error": f"request is not JSON: {e}"})
            continue
        request_id = request.get("id") if isinstance(request, dict) else None
        if not isinstance(request_id, int) or isinstance(request_id, bool):
            send({"error": "request has no integer id"})
            continue
        try:
            detections = detect(model, request["image"], request.get("prompt", ""), args)
            send({"id": request_id, "detections": detections})
        except Exception as e:  # this frame failed: say so and keep serving
            send({"id": request_id, "error": f"{type(e).__name__}: {e}"})
    # End of input: ART-VS is done with us.


if __name__ == "__main__":
    main()
