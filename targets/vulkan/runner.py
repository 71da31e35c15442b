"""SPIR-V through the Vulkan API (the `vulkan` package's cffi bindings; Mesa lavapipe on a
machine without a GPU): the module the pack ships, run as it is.

The runner of the vulkan target (target.toml `runner = "vulkan"`). A request carrying the
pack's compiled module (RunRequest.binary) runs those bytes; one without (a hand-written
probe), or one asking for preprocessor defines (the exact-filtering form, which no pack
ships), runs the source compiled the way the pack's is (shadergen.binaries, cached).

Device: the spec ``"[name][:index]"`` (shadergen.runners.base): a substring of the device
name (``llvmpipe``) and an index among the matching devices, else SHADERGEN_VK_DEVICE (an
index); default the first device.

Conventions, those of every runner: textures are RGBA float32 (R32G32B32A32_SFLOAT), clamp
to edge, nearest or linear as declared; outputs RGBA float32 cleared to 0. Row order: row 0
of every array is the image's first row in memory, which is pixel y 0 (gl_FragCoord.y 0.5,
gl_GlobalInvocationID.y 0) in Vulkan as in GL; Vulkan *presents* that row at the top, GL at
the bottom, which changes nothing a pass computes (interface.py, "Row order"). Arrays go in
and come back unflipped.

The module is bound by what it declares (targets/vulkan/spirv.py reads it): textures by name
to their combined image samplers, the uniform block by member name and offset, in push
constants or a uniform buffer, compute outputs to the storage images sg_img_<o>, fragment
outputs sg_frag_<o> to the colour attachments at their locations. The reflection test holds
the manifest (interface.py) to the same declarations.
"""
from __future__ import annotations

import struct
from contextlib import contextmanager

import numpy as np

from shadergen.runners.base import (PROBE_N, BackendUnavailable, CompileError, PassTimes,
                                    copy_texels,
                                    Runner, RunRequest, env_index, parse_device, with_defines)
from shadergen.targets.vulkan.spirv import reflect

TARGET = "vulkan"   # the target whose [binary] compiles what comes without a module
_PROBE = f"""#version 450 core
layout(set = 0, binding = 0) uniform sampler2D t;
layout(location = 0) out vec4 sg_frag_o;
void main() {{
    float f = (gl_FragCoord.x - 0.13) / {PROBE_N}.0;
    sg_frag_o = texture(t, vec2((0.5 + f) * 0.5, 0.5));
}}
"""
# parameter type -> (struct format char, components) of a uniform in the block
_PACK = {"float": ("f", 1), "int": ("i", 1), "bool": ("I", 1), "vec2": ("f", 2),
         "vec3": ("f", 3), "vec4": ("f", 4), "color": ("f", 3), "ivec2": ("i", 2)}


def _compile(source: str, stage: str, entry: str) -> bytes:
    from shadergen.binaries import compile_source
    from shadergen.target import targets
    return compile_source(targets()[TARGET], source, stage, entry)


def block_size(block: dict, values: dict[str, tuple[str, object]]) -> int:
    """Bytes the block spans (to its last member's end, rounded up to 16, std140's
    structure alignment); every member must have a value, else CompileError."""
    missing = sorted(set(block["members"]) - set(values))
    if missing:
        raise CompileError(f"the module's {block['name']} block has members no value is "
                           f"given for: {', '.join(missing)}")
    end = max([block["members"][n] + 4 * _PACK[values[n][0]][1] for n in block["members"]]
              + [4])
    return -(-end // 16) * 16


def block_bytes(block: dict, size: int, values: dict[str, tuple[str, object]]) -> bytes:
    """The uniform block's bytes: each value at its member's offset (values absent from
    the block, which the compiler may drop, are skipped)."""
    data = bytearray(size)
    for name, (type_, value) in values.items():
        if name not in block["members"]:
            continue
        fmt, n = _PACK[type_]
        items = list(value) if n > 1 else [int(bool(value))] if type_ == "bool" else [value]
        struct.pack_into(f"<{n}{fmt}", data, block["members"][name], *items)
    return bytes(data)


# The bandwidth probe (Runner.copy_request): texel in, texel out.
_COPY = """#version 450 core
layout(set = 0, binding = 0) uniform sampler2D t;
layout(location = 0) out vec4 sg_frag_o;
void main() { sg_frag_o = texelFetch(t, ivec2(gl_FragCoord.xy), 0); }
"""


def _empty_request(req: RunRequest, info: dict) -> RunRequest:
    """A pass of `req`'s size, stage and outputs writing 0 to each: what a pass costs without
    a shader (subtracted from the pass's wall time on a CPU device)."""
    outs = list(req.outputs)
    if info["stage"] == "comp":
        lx, ly, _ = info["local_size"] or (1, 1, 1)
        decl = "".join(f"layout(set = 0, binding = {i}, rgba32f) writeonly uniform image2D "
                       f"sg_img_{o};\n" for i, o in enumerate(outs))
        body = "".join(f" imageStore(sg_img_{o}, p, vec4(0.0));" for o in outs)
        src = (f"#version 450 core\nlayout(local_size_x = {lx}, local_size_y = {ly}) in;\n"
               f"{decl}void main() {{ ivec2 p = ivec2(gl_GlobalInvocationID.xy);"
               f" if (any(greaterThanEqual(p, ivec2({req.size[0]}, {req.size[1]})))) return;"
               f"{body} }}\n")
        return RunRequest(src, "main", req.size, {}, {}, outputs=outs, stage="comp")
    decl = "".join(f"layout(location = {i}) out vec4 sg_frag_{o};\n" for i, o in enumerate(outs))
    body = "".join(f" sg_frag_{o} = vec4(0.0);" for o in outs)
    return RunRequest(f"#version 450 core\n{decl}void main() {{{body} }}\n", "main", req.size,
                      {}, {}, outputs=outs, stage="frag")


class VulkanRunner(Runner):
    name = "vulkan"

    def __init__(self, device: str | None = None):
        try:
            import vulkan as vk
        except (ImportError, OSError) as e:   # the package, or the loader it opens
            raise BackendUnavailable(f"no Vulkan loader: {e} (pip install vulkan; apt "
                                     f"install libvulkan1 mesa-vulkan-drivers)")
        self.vk = vk
        name, index = parse_device(device)
        if index is None:
            index = env_index("SHADERGEN_VK_DEVICE")
        app = vk.VkApplicationInfo(sType=vk.VK_STRUCTURE_TYPE_APPLICATION_INFO,
                                   pApplicationName="shadergen", pEngineName="shadergen",
                                   apiVersion=vk.VK_MAKE_VERSION(1, 1, 0))
        try:
            self.instance = vk.vkCreateInstance(vk.VkInstanceCreateInfo(
                sType=vk.VK_STRUCTURE_TYPE_INSTANCE_CREATE_INFO, pApplicationInfo=app), None)
            devices = vk.vkEnumeratePhysicalDevices(self.instance)
        except vk.VkError as e:
            raise BackendUnavailable(f"no Vulkan driver ({type(e).__name__}; apt install "
                                     f"mesa-vulkan-drivers)")
        found = [d for d in devices if name is None or name.lower() in
                 vk.vkGetPhysicalDeviceProperties(d).deviceName.lower()]
        if not found or (index or 0) >= len(found):
            listed = ", ".join(vk.vkGetPhysicalDeviceProperties(d).deviceName for d in devices)
            raise BackendUnavailable(
                f"no Vulkan device {device or index or ''} (devices: {listed})" if listed else
                "no Vulkan device (apt install mesa-vulkan-drivers)")
        self.physical = found[index or 0]
        self.props = vk.vkGetPhysicalDeviceProperties(self.physical)
        if self.props.apiVersion < vk.VK_MAKE_VERSION(1, 1, 0):
            raise BackendUnavailable(f"{self.props.deviceName} is a Vulkan 1.0 device; "
                                     f"the vulkan target's SPIR-V is 1.3 (Vulkan 1.1)")
        fmt = vk.vkGetPhysicalDeviceFormatProperties(self.physical,
                                                     vk.VK_FORMAT_R32G32B32A32_SFLOAT)
        need = {"sampled image": vk.VK_FORMAT_FEATURE_SAMPLED_IMAGE_BIT,
                "colour attachment": vk.VK_FORMAT_FEATURE_COLOR_ATTACHMENT_BIT,
                "storage image": vk.VK_FORMAT_FEATURE_STORAGE_IMAGE_BIT}
        lacks = [k for k, bit in need.items() if not fmt.optimalTilingFeatures & bit]
        if lacks:
            raise BackendUnavailable(f"{self.props.deviceName}: R32G32B32A32_SFLOAT is no "
                                     f"{', '.join(lacks)} here")
        # rgba32float filtering is optional in Vulkan (s43.3, not in the required formats)
        self.linear_ok = bool(fmt.optimalTilingFeatures &
                              vk.VK_FORMAT_FEATURE_SAMPLED_IMAGE_FILTER_LINEAR_BIT)
        families = vk.vkGetPhysicalDeviceQueueFamilyProperties(self.physical)
        both = vk.VK_QUEUE_GRAPHICS_BIT | vk.VK_QUEUE_COMPUTE_BIT
        family = next((i for i, f in enumerate(families) if f.queueFlags & both == both), None)
        if family is None:
            raise BackendUnavailable(f"{self.props.deviceName} has no graphics+compute queue")
        queue = vk.VkDeviceQueueCreateInfo(sType=vk.VK_STRUCTURE_TYPE_DEVICE_QUEUE_CREATE_INFO,
                                           queueFamilyIndex=family, queueCount=1,
                                           pQueuePriorities=[1.0])
        self.device = vk.vkCreateDevice(self.physical, vk.VkDeviceCreateInfo(
            sType=vk.VK_STRUCTURE_TYPE_DEVICE_CREATE_INFO, queueCreateInfoCount=1,
            pQueueCreateInfos=[queue]), None)
        self.queue = vk.vkGetDeviceQueue(self.device, family, 0)
        self.pool = vk.vkCreateCommandPool(self.device, vk.VkCommandPoolCreateInfo(
            sType=vk.VK_STRUCTURE_TYPE_COMMAND_POOL_CREATE_INFO, queueFamilyIndex=family,
            flags=vk.VK_COMMAND_POOL_CREATE_RESET_COMMAND_BUFFER_BIT), None)
        self.memory = vk.vkGetPhysicalDeviceMemoryProperties(self.physical)
        self.samplers = {f: self._sampler(f) for f in ("nearest", "linear")}
        self._vertex = None

    def describe(self) -> str:
        v = self.props.apiVersion
        return f"{self.props.deviceName} / Vulkan {v >> 22}.{(v >> 12) & 1023}.{v & 4095}"

    # ---- resources ----------------------------------------------------------------------
    def _sampler(self, flt: str):
        vk = self.vk
        f = vk.VK_FILTER_LINEAR if flt == "linear" else vk.VK_FILTER_NEAREST
        edge = vk.VK_SAMPLER_ADDRESS_MODE_CLAMP_TO_EDGE
        return vk.vkCreateSampler(self.device, vk.VkSamplerCreateInfo(
            sType=vk.VK_STRUCTURE_TYPE_SAMPLER_CREATE_INFO, magFilter=f, minFilter=f,
            mipmapMode=vk.VK_SAMPLER_MIPMAP_MODE_NEAREST, addressModeU=edge,
            addressModeV=edge, addressModeW=edge, maxLod=0.0), None)

    def _memory_type(self, bits: int, flags: int) -> int:
        for i in range(self.memory.memoryTypeCount):
            if bits & (1 << i) and self.memory.memoryTypes[i].propertyFlags & flags == flags:
                return i
        raise RuntimeError(f"no Vulkan memory type with flags {flags:#x}")

    def _allocate(self, req, flags: int):
        vk = self.vk
        return vk.vkAllocateMemory(self.device, vk.VkMemoryAllocateInfo(
            sType=vk.VK_STRUCTURE_TYPE_MEMORY_ALLOCATE_INFO, allocationSize=req.size,
            memoryTypeIndex=self._memory_type(req.memoryTypeBits, flags)), None)

    def _buffer(self, size: int, usage: int, free: list):
        """A host-visible, coherent buffer (staging, read-back, uniforms)."""
        vk = self.vk
        buf = vk.vkCreateBuffer(self.device, vk.VkBufferCreateInfo(
            sType=vk.VK_STRUCTURE_TYPE_BUFFER_CREATE_INFO, size=size, usage=usage,
            sharingMode=vk.VK_SHARING_MODE_EXCLUSIVE), None)
        mem = self._allocate(vk.vkGetBufferMemoryRequirements(self.device, buf),
                             vk.VK_MEMORY_PROPERTY_HOST_VISIBLE_BIT |
                             vk.VK_MEMORY_PROPERTY_HOST_COHERENT_BIT)
        vk.vkBindBufferMemory(self.device, buf, mem, 0)
        free.append(lambda: (vk.vkDestroyBuffer(self.device, buf, None),
                             vk.vkFreeMemory(self.device, mem, None)))
        return buf, mem

    def _write(self, mem, data: bytes) -> None:
        m = self.vk.vkMapMemory(self.device, mem, 0, len(data), 0)
        m[:] = data
        self.vk.vkUnmapMemory(self.device, mem)

    def _read(self, mem, size: int) -> bytes:
        m = self.vk.vkMapMemory(self.device, mem, 0, size, 0)
        data = bytes(m[:])
        self.vk.vkUnmapMemory(self.device, mem)
        return data

    def _image(self, w: int, h: int, usage: int, free: list):
        """A device-local R32G32B32A32_SFLOAT image and its view."""
        vk = self.vk
        img = vk.vkCreateImage(self.device, vk.VkImageCreateInfo(
            sType=vk.VK_STRUCTURE_TYPE_IMAGE_CREATE_INFO, imageType=vk.VK_IMAGE_TYPE_2D,
            format=vk.VK_FORMAT_R32G32B32A32_SFLOAT, extent=vk.VkExtent3D(w, h, 1),
            mipLevels=1, arrayLayers=1, samples=vk.VK_SAMPLE_COUNT_1_BIT,
            tiling=vk.VK_IMAGE_TILING_OPTIMAL, usage=usage,
            sharingMode=vk.VK_SHARING_MODE_EXCLUSIVE,
            initialLayout=vk.VK_IMAGE_LAYOUT_UNDEFINED), None)
        mem = self._allocate(vk.vkGetImageMemoryRequirements(self.device, img),
                             vk.VK_MEMORY_PROPERTY_DEVICE_LOCAL_BIT)
        vk.vkBindImageMemory(self.device, img, mem, 0)
        view = vk.vkCreateImageView(self.device, vk.VkImageViewCreateInfo(
            sType=vk.VK_STRUCTURE_TYPE_IMAGE_VIEW_CREATE_INFO, image=img,
            viewType=vk.VK_IMAGE_VIEW_TYPE_2D, format=vk.VK_FORMAT_R32G32B32A32_SFLOAT,
            subresourceRange=self._whole()), None)
        free.append(lambda: (vk.vkDestroyImageView(self.device, view, None),
                             vk.vkDestroyImage(self.device, img, None),
                             vk.vkFreeMemory(self.device, mem, None)))
        return img, view

    def _whole(self):
        vk = self.vk
        return vk.VkImageSubresourceRange(aspectMask=vk.VK_IMAGE_ASPECT_COLOR_BIT,
                                          baseMipLevel=0, levelCount=1, baseArrayLayer=0,
                                          layerCount=1)

    def _barrier(self, cmd, img, old: int, new: int, src_access: int, dst_access: int):
        vk = self.vk
        vk.vkCmdPipelineBarrier(
            cmd, vk.VK_PIPELINE_STAGE_ALL_COMMANDS_BIT, vk.VK_PIPELINE_STAGE_ALL_COMMANDS_BIT,
            0, 0, None, 0, None, 1, [vk.VkImageMemoryBarrier(
                sType=vk.VK_STRUCTURE_TYPE_IMAGE_MEMORY_BARRIER, srcAccessMask=src_access,
                dstAccessMask=dst_access, oldLayout=old, newLayout=new,
                srcQueueFamilyIndex=vk.VK_QUEUE_FAMILY_IGNORED,
                dstQueueFamilyIndex=vk.VK_QUEUE_FAMILY_IGNORED, image=img,
                subresourceRange=self._whole())])

    def _copy_region(self, w: int, h: int):
        vk = self.vk
        return vk.VkBufferImageCopy(
            bufferOffset=0, bufferRowLength=0, bufferImageHeight=0,
            imageSubresource=vk.VkImageSubresourceLayers(
                aspectMask=vk.VK_IMAGE_ASPECT_COLOR_BIT, mipLevel=0, baseArrayLayer=0,
                layerCount=1),
            imageOffset=vk.VkOffset3D(0, 0, 0), imageExtent=vk.VkExtent3D(w, h, 1))

    def _module(self, code: bytes, free: list):
        vk = self.vk
        mod = vk.vkCreateShaderModule(self.device, vk.VkShaderModuleCreateInfo(
            sType=vk.VK_STRUCTURE_TYPE_SHADER_MODULE_CREATE_INFO, codeSize=len(code),
            pCode=code), None)
        free.append(lambda: vk.vkDestroyShaderModule(self.device, mod, None))
        return mod

    # ---- running ------------------------------------------------------------------------
    def _module_for(self, req: RunRequest) -> bytes:
        """The bytes to run: the shipped module, else the source compiled as the pack's is
        (with the requested defines: the exact-filtering form, which no pack ships)."""
        if req.binary is not None and not req.defines:
            return req.binary
        stage = "comp" if req.stage in ("comp", "compute") else None
        if stage is None:
            from shadergen.targets.glsl.runner import compute_local_size
            stage = "comp" if req.stage != "frag" and compute_local_size(req.source) else "frag"
        return _compile(with_defines(req.source, req.defines), stage, req.entry)

    def run(self, req: RunRequest) -> dict[str, np.ndarray]:
        with self._held() as free:
            return self._run(req, *self._checked(req), free)

    @contextmanager
    def _held(self):
        """The list the Vulkan objects' destroy calls go in, run in reverse once the device
        is idle."""
        free: list = []
        try:
            yield free
        finally:
            self.vk.vkDeviceWaitIdle(self.device)
            for f in reversed(free):
                f()

    @property
    def on_cpu(self) -> bool:
        """Whether the device runs shaders on the CPU (lavapipe): timed on the wall clock."""
        return self.props.deviceType == self.vk.VK_PHYSICAL_DEVICE_TYPE_CPU

    def copy_request(self, size: tuple[int, int]) -> RunRequest:
        return RunRequest(_COPY, "main", size, {"t": copy_texels(size)}, {"t": "nearest"},
                          outputs=["o"], stage="frag")

    def time_pass(self, req: RunRequest, repeat: int, warmup: int = 2) -> PassTimes:
        """The pass alone, submitted again and again after one upload: on a CPU device the
        wall time of submit + wait, interleaved with an empty pass of the same size and
        outputs (as the GL runner on llvmpipe); on a GPU the device's timestamps around it."""
        cpu = self.on_cpu
        with self._held() as free:
            code, info = self._checked(req)
            runs = [self._run(req, code, info, free, timer="wall" if cpu else "timestamps")]
            if cpu:
                empty = _empty_request(req, info)
                runs.append(self._run(empty, *self._checked(empty), free, timer="wall"))
            for _ in range(warmup):
                for once in runs:
                    once()
            samples, empties = [], []
            for _ in range(repeat):        # interleaved: a load change hits both alike
                samples.append(runs[0]())
                if cpu:
                    empties.append(runs[1]())
            return PassTimes(samples, empties, "wall-minus-empty" if cpu else "timestamps")

    def _checked(self, req: RunRequest) -> tuple[bytes, dict]:
        """The module to run for `req` and what it declares; CompileError if it cannot."""
        code = self._module_for(req)
        try:
            info = reflect(code)
        except ValueError as e:
            raise CompileError(f"the module is not SPIR-V: {e}")
        if req.stage in ("comp", "compute") and info["stage"] != "comp":
            raise CompileError(f"compute stage requested but the module's entry point is a "
                               f"{info['stage']} shader")
        if info["stage"] not in ("frag", "comp"):
            raise CompileError(f"the module's entry point is a {info['stage']} shader")
        if any(req.filters.get(n) == "linear" for n in req.textures) and not self.linear_ok:
            raise CompileError(f"{self.props.deviceName} cannot filter R32G32B32A32_SFLOAT "
                               f"linearly (VK_FORMAT_FEATURE_SAMPLED_IMAGE_FILTER_LINEAR_BIT)")
        return code, info

    def _run(self, req: RunRequest, code: bytes, info: dict, free: list, timer=None):
        """Upload, run the pass and read back: the outputs. With `timer` ("wall" or
        "timestamps") the uploads run once and the result is a function that runs the pass
        alone again and returns its seconds (what `free` holds must outlive it)."""
        vk, dev, (w, h) = self.vk, self.device, req.size
        compute = info["stage"] == "comp"
        stage_bit = vk.VK_SHADER_STAGE_COMPUTE_BIT if compute else \
            vk.VK_SHADER_STAGE_FRAGMENT_BIT
        res = info["resources"]
        block = info["block"]
        values = {**req.uniforms, "sg_size": ("ivec2", tuple(req.size))}
        size_block = block_size(block, values) if block else 0
        # descriptor set 0: every binding the module declares
        bindings, writes = [], []
        kinds = {"combined_image_sampler": vk.VK_DESCRIPTOR_TYPE_COMBINED_IMAGE_SAMPLER,
                 "storage_image": vk.VK_DESCRIPTOR_TYPE_STORAGE_IMAGE}
        for name, r in sorted(res.items(), key=lambda kv: kv[1]["binding"]):
            if r["kind"] not in kinds or r["set"] != 0:
                raise CompileError(f"{name}: a {r['kind']} in set {r['set']}: this runner "
                                   f"binds combined image samplers and storage images of set 0")
            bindings.append((r["binding"], kinds[r["kind"]]))
        if block and block["kind"] == "uniform_buffer":
            bindings.append((block["binding"], vk.VK_DESCRIPTOR_TYPE_UNIFORM_BUFFER))
        set_layout = vk.vkCreateDescriptorSetLayout(dev, vk.VkDescriptorSetLayoutCreateInfo(
            sType=vk.VK_STRUCTURE_TYPE_DESCRIPTOR_SET_LAYOUT_CREATE_INFO,
            bindingCount=len(bindings), pBindings=[
                vk.VkDescriptorSetLayoutBinding(binding=b, descriptorType=t,
                                                descriptorCount=1, stageFlags=stage_bit)
                for b, t in bindings]), None)
        free.append(lambda: vk.vkDestroyDescriptorSetLayout(dev, set_layout, None))
        push = [vk.VkPushConstantRange(stageFlags=stage_bit, offset=0, size=size_block)] \
            if block and block["kind"] == "push_constant" else []
        layout = vk.vkCreatePipelineLayout(dev, vk.VkPipelineLayoutCreateInfo(
            sType=vk.VK_STRUCTURE_TYPE_PIPELINE_LAYOUT_CREATE_INFO, setLayoutCount=1,
            pSetLayouts=[set_layout], pushConstantRangeCount=len(push),
            pPushConstantRanges=push or None), None)
        free.append(lambda: vk.vkDestroyPipelineLayout(dev, layout, None))
        pool_sizes = {}
        for _, t in bindings:
            pool_sizes[t] = pool_sizes.get(t, 0) + 1
        dpool = vk.vkCreateDescriptorPool(dev, vk.VkDescriptorPoolCreateInfo(
            sType=vk.VK_STRUCTURE_TYPE_DESCRIPTOR_POOL_CREATE_INFO, maxSets=1,
            poolSizeCount=len(pool_sizes), pPoolSizes=[
                vk.VkDescriptorPoolSize(type=t, descriptorCount=n)
                for t, n in pool_sizes.items()] or None), None)
        free.append(lambda: vk.vkDestroyDescriptorPool(dev, dpool, None))
        dset = vk.vkAllocateDescriptorSets(dev, vk.VkDescriptorSetAllocateInfo(
            sType=vk.VK_STRUCTURE_TYPE_DESCRIPTOR_SET_ALLOCATE_INFO, descriptorPool=dpool,
            descriptorSetCount=1, pSetLayouts=[set_layout]))[0]

        cmd = vk.vkAllocateCommandBuffers(dev, vk.VkCommandBufferAllocateInfo(
            sType=vk.VK_STRUCTURE_TYPE_COMMAND_BUFFER_ALLOCATE_INFO, commandPool=self.pool,
            level=vk.VK_COMMAND_BUFFER_LEVEL_PRIMARY, commandBufferCount=1))[0]
        free.append(lambda: vk.vkFreeCommandBuffers(dev, self.pool, 1, [cmd]))
        vk.vkBeginCommandBuffer(cmd, vk.VkCommandBufferBeginInfo(
            sType=vk.VK_STRUCTURE_TYPE_COMMAND_BUFFER_BEGIN_INFO,
            flags=vk.VK_COMMAND_BUFFER_USAGE_ONE_TIME_SUBMIT_BIT))
        # inputs: staged, copied, then read-only; bound by name to their samplers
        read_only = vk.VK_IMAGE_LAYOUT_SHADER_READ_ONLY_OPTIMAL
        for name, arr in req.textures.items():
            if name not in res:          # declared but unused: the compiler dropped it
                continue
            arr = np.ascontiguousarray(arr, np.float32)
            th, tw = arr.shape[:2]
            staging, smem = self._buffer(arr.nbytes, vk.VK_BUFFER_USAGE_TRANSFER_SRC_BIT, free)
            self._write(smem, arr.tobytes())
            img, view = self._image(tw, th, vk.VK_IMAGE_USAGE_SAMPLED_BIT |
                                    vk.VK_IMAGE_USAGE_TRANSFER_DST_BIT, free)
            self._barrier(cmd, img, vk.VK_IMAGE_LAYOUT_UNDEFINED,
                          vk.VK_IMAGE_LAYOUT_TRANSFER_DST_OPTIMAL, 0,
                          vk.VK_ACCESS_TRANSFER_WRITE_BIT)
            vk.vkCmdCopyBufferToImage(cmd, staging, img,
                                      vk.VK_IMAGE_LAYOUT_TRANSFER_DST_OPTIMAL, 1,
                                      [self._copy_region(tw, th)])
            self._barrier(cmd, img, vk.VK_IMAGE_LAYOUT_TRANSFER_DST_OPTIMAL, read_only,
                          vk.VK_ACCESS_TRANSFER_WRITE_BIT, vk.VK_ACCESS_SHADER_READ_BIT)
            writes.append((res[name]["binding"], vk.VK_DESCRIPTOR_TYPE_COMBINED_IMAGE_SAMPLER,
                           vk.VkDescriptorImageInfo(
                               sampler=self.samplers[req.filters.get(name, "nearest")],
                               imageView=view, imageLayout=read_only), None))
        data = block_bytes(block, size_block, values) if block else b""
        if block and block["kind"] == "uniform_buffer":
            ubo, umem = self._buffer(size_block, vk.VK_BUFFER_USAGE_UNIFORM_BUFFER_BIT, free)
            self._write(umem, data)
            writes.append((block["binding"], vk.VK_DESCRIPTOR_TYPE_UNIFORM_BUFFER, None,
                           vk.VkDescriptorBufferInfo(buffer=ubo, offset=0, range=size_block)))
        # outputs
        targets = []
        general = vk.VK_IMAGE_LAYOUT_GENERAL
        for i, o in enumerate(req.outputs):
            usage = vk.VK_IMAGE_USAGE_TRANSFER_SRC_BIT | (
                vk.VK_IMAGE_USAGE_STORAGE_BIT | vk.VK_IMAGE_USAGE_TRANSFER_DST_BIT if compute
                else vk.VK_IMAGE_USAGE_COLOR_ATTACHMENT_BIT)
            img, view = self._image(w, h, usage, free)
            targets.append((o, img, view))
            if compute:
                r = res.get(f"sg_img_{o}")
                if r is None:
                    raise CompileError(f"compute module has no storage image sg_img_{o} for "
                                       f"output {o!r}")
                self._barrier(cmd, img, vk.VK_IMAGE_LAYOUT_UNDEFINED,
                              vk.VK_IMAGE_LAYOUT_TRANSFER_DST_OPTIMAL, 0,
                              vk.VK_ACCESS_TRANSFER_WRITE_BIT)
                vk.vkCmdClearColorImage(cmd, img, vk.VK_IMAGE_LAYOUT_TRANSFER_DST_OPTIMAL,
                                        vk.VkClearColorValue(float32=[0.0] * 4), 1,
                                        [self._whole()])
                self._barrier(cmd, img, vk.VK_IMAGE_LAYOUT_TRANSFER_DST_OPTIMAL, general,
                              vk.VK_ACCESS_TRANSFER_WRITE_BIT, vk.VK_ACCESS_SHADER_WRITE_BIT)
                writes.append((r["binding"], vk.VK_DESCRIPTOR_TYPE_STORAGE_IMAGE,
                               vk.VkDescriptorImageInfo(imageView=view, imageLayout=general),
                               None))
        if writes:
            vk.vkUpdateDescriptorSets(dev, len(writes), [
                vk.VkWriteDescriptorSet(
                    sType=vk.VK_STRUCTURE_TYPE_WRITE_DESCRIPTOR_SET, dstSet=dset,
                    dstBinding=b, descriptorCount=1, descriptorType=t,
                    pImageInfo=[image] if image is not None else None,
                    pBufferInfo=[buf] if buf is not None else None)
                for b, t, image, buf in writes], 0, None)
        entry = info["entry"]
        module = self._module(code, free)
        if compute:
            # held in a name: copied into the create info by value, the struct's own
            # reference is what keeps its pName string alive (cffi frees it with the struct)
            shader = vk.VkPipelineShaderStageCreateInfo(
                sType=vk.VK_STRUCTURE_TYPE_PIPELINE_SHADER_STAGE_CREATE_INFO,
                stage=stage_bit, module=module, pName=entry)
            pipe = vk.vkCreateComputePipelines(dev, None, 1, [vk.VkComputePipelineCreateInfo(
                sType=vk.VK_STRUCTURE_TYPE_COMPUTE_PIPELINE_CREATE_INFO, stage=shader,
                layout=layout)], None)[0]
            bind_point = vk.VK_PIPELINE_BIND_POINT_COMPUTE
        else:
            pipe, render_pass, fb = self._graphics(req, info, module, layout, targets, free)
            bind_point = vk.VK_PIPELINE_BIND_POINT_GRAPHICS
        free.append(lambda: vk.vkDestroyPipeline(dev, pipe, None))

        def record(cmd):               # the pass itself
            if not compute:
                vk.vkCmdBeginRenderPass(cmd, vk.VkRenderPassBeginInfo(
                    sType=vk.VK_STRUCTURE_TYPE_RENDER_PASS_BEGIN_INFO, renderPass=render_pass,
                    framebuffer=fb, renderArea=vk.VkRect2D(vk.VkOffset2D(0, 0),
                                                           vk.VkExtent2D(w, h)),
                    clearValueCount=len(targets), pClearValues=[
                        vk.VkClearValue(color=vk.VkClearColorValue(float32=[0.0] * 4))
                        for _ in targets]), vk.VK_SUBPASS_CONTENTS_INLINE)
            vk.vkCmdBindPipeline(cmd, bind_point, pipe)
            vk.vkCmdBindDescriptorSets(cmd, bind_point, layout, 0, 1, [dset], 0, None)
            if push:
                vk.vkCmdPushConstants(cmd, layout, stage_bit, 0, size_block,
                                      vk.ffi.new("char[]", data))
            if compute:
                lx, ly, _ = info["local_size"] or (1, 1, 1)
                vk.vkCmdDispatch(cmd, -(-w // lx), -(-h // ly), 1)
            else:
                vk.vkCmdDraw(cmd, 3, 1, 0, 0)
                vk.vkCmdEndRenderPass(cmd)
        if timer is not None:
            vk.vkEndCommandBuffer(cmd)
            self._submit([cmd], free)
            return self._repeatable(record, timer, free)
        record(cmd)
        # read back: row 0 of the image is row 0 of the array (no flip: the module docstring)
        readback = []
        for o, img, _ in targets:
            if compute:
                self._barrier(cmd, img, general, vk.VK_IMAGE_LAYOUT_TRANSFER_SRC_OPTIMAL,
                              vk.VK_ACCESS_SHADER_WRITE_BIT, vk.VK_ACCESS_TRANSFER_READ_BIT)
            buf, mem = self._buffer(w * h * 16, vk.VK_BUFFER_USAGE_TRANSFER_DST_BIT, free)
            vk.vkCmdCopyImageToBuffer(cmd, img, vk.VK_IMAGE_LAYOUT_TRANSFER_SRC_OPTIMAL, buf,
                                      1, [self._copy_region(w, h)])
            readback.append((o, mem))
        vk.vkEndCommandBuffer(cmd)
        self._submit([cmd], free)
        return {o: np.frombuffer(self._read(mem, w * h * 16), np.float32)
                .reshape(h, w, 4).copy() for o, mem in readback}

    def _submit(self, cmds: list, free: list) -> None:
        """Submit the command buffers and wait for them (a fence made once per `free`)."""
        vk, dev = self.vk, self.device
        fence = vk.vkCreateFence(dev, vk.VkFenceCreateInfo(
            sType=vk.VK_STRUCTURE_TYPE_FENCE_CREATE_INFO), None)
        free.append(lambda: vk.vkDestroyFence(dev, fence, None))
        vk.vkQueueSubmit(self.queue, 1, [vk.VkSubmitInfo(
            sType=vk.VK_STRUCTURE_TYPE_SUBMIT_INFO, commandBufferCount=len(cmds),
            pCommandBuffers=cmds)], fence)
        vk.vkWaitForFences(dev, 1, [fence], vk.VK_TRUE, 60 * 10 ** 9)

    def _repeatable(self, record, timer: str, free: list):
        """A command buffer holding only the pass (between two timestamps when `timer` is
        "timestamps"), and the function that submits it and returns its seconds."""
        import time
        vk, dev = self.vk, self.device
        cmd = vk.vkAllocateCommandBuffers(dev, vk.VkCommandBufferAllocateInfo(
            sType=vk.VK_STRUCTURE_TYPE_COMMAND_BUFFER_ALLOCATE_INFO, commandPool=self.pool,
            level=vk.VK_COMMAND_BUFFER_LEVEL_PRIMARY, commandBufferCount=1))[0]
        free.append(lambda: vk.vkFreeCommandBuffers(dev, self.pool, 1, [cmd]))
        stamps = timer == "timestamps"
        if stamps:
            pool = vk.vkCreateQueryPool(dev, vk.VkQueryPoolCreateInfo(
                sType=vk.VK_STRUCTURE_TYPE_QUERY_POOL_CREATE_INFO,
                queryType=vk.VK_QUERY_TYPE_TIMESTAMP, queryCount=2), None)
            free.append(lambda: vk.vkDestroyQueryPool(dev, pool, None))
        vk.vkBeginCommandBuffer(cmd, vk.VkCommandBufferBeginInfo(
            sType=vk.VK_STRUCTURE_TYPE_COMMAND_BUFFER_BEGIN_INFO))
        if stamps:
            vk.vkCmdResetQueryPool(cmd, pool, 0, 2)
            vk.vkCmdWriteTimestamp(cmd, vk.VK_PIPELINE_STAGE_TOP_OF_PIPE_BIT, pool, 0)
        record(cmd)
        if stamps:
            vk.vkCmdWriteTimestamp(cmd, vk.VK_PIPELINE_STAGE_BOTTOM_OF_PIPE_BIT, pool, 1)
        vk.vkEndCommandBuffer(cmd)
        fence = vk.vkCreateFence(dev, vk.VkFenceCreateInfo(
            sType=vk.VK_STRUCTURE_TYPE_FENCE_CREATE_INFO), None)
        free.append(lambda: vk.vkDestroyFence(dev, fence, None))
        period = self.props.limits.timestampPeriod * 1e-9       # seconds a tick

        def once() -> float:
            t0 = time.perf_counter()
            vk.vkQueueSubmit(self.queue, 1, [vk.VkSubmitInfo(
                sType=vk.VK_STRUCTURE_TYPE_SUBMIT_INFO, commandBufferCount=1,
                pCommandBuffers=[cmd])], fence)
            vk.vkWaitForFences(dev, 1, [fence], vk.VK_TRUE, 60 * 10 ** 9)
            wall = time.perf_counter() - t0
            vk.vkResetFences(dev, 1, [fence])
            if not stamps:
                return wall
            ticks = vk.ffi.new("uint64_t[2]")
            vk.vkGetQueryPoolResults(dev, pool, 0, 2, vk.ffi.sizeof(ticks), ticks, 8,
                                     vk.VK_QUERY_RESULT_64_BIT | vk.VK_QUERY_RESULT_WAIT_BIT)
            return (ticks[1] - ticks[0]) * period
        return once

    def _graphics(self, req, info, module, layout, targets, free):
        """The render pass (output i: colour attachment i, cleared to 0, left ready to copy),
        framebuffer and pipeline of a full-screen triangle for a fragment module."""
        vk, dev, (w, h) = self.vk, self.device, req.size
        where = info["outputs"]
        for i, (o, _, _) in enumerate(targets):
            if where.get(f"sg_frag_{o}", i) != i:
                raise CompileError(f"output sg_frag_{o} is at location "
                                   f"{where[f'sg_frag_{o}']}, not {i}")
        attachments = [vk.VkAttachmentDescription(
            format=vk.VK_FORMAT_R32G32B32A32_SFLOAT, samples=vk.VK_SAMPLE_COUNT_1_BIT,
            loadOp=vk.VK_ATTACHMENT_LOAD_OP_CLEAR, storeOp=vk.VK_ATTACHMENT_STORE_OP_STORE,
            stencilLoadOp=vk.VK_ATTACHMENT_LOAD_OP_DONT_CARE,
            stencilStoreOp=vk.VK_ATTACHMENT_STORE_OP_DONT_CARE,
            initialLayout=vk.VK_IMAGE_LAYOUT_UNDEFINED,
            finalLayout=vk.VK_IMAGE_LAYOUT_TRANSFER_SRC_OPTIMAL) for _ in targets]
        refs = [vk.VkAttachmentReference(attachment=i,
                                         layout=vk.VK_IMAGE_LAYOUT_COLOR_ATTACHMENT_OPTIMAL)
                for i in range(len(targets))]
        subpass = vk.VkSubpassDescription(
            pipelineBindPoint=vk.VK_PIPELINE_BIND_POINT_GRAPHICS,
            colorAttachmentCount=len(refs), pColorAttachments=refs)
        # the copies after the pass wait for its colour writes
        dependency = vk.VkSubpassDependency(
            srcSubpass=0, dstSubpass=vk.VK_SUBPASS_EXTERNAL,
            srcStageMask=vk.VK_PIPELINE_STAGE_COLOR_ATTACHMENT_OUTPUT_BIT,
            dstStageMask=vk.VK_PIPELINE_STAGE_TRANSFER_BIT,
            srcAccessMask=vk.VK_ACCESS_COLOR_ATTACHMENT_WRITE_BIT,
            dstAccessMask=vk.VK_ACCESS_TRANSFER_READ_BIT)
        render_pass = vk.vkCreateRenderPass(dev, vk.VkRenderPassCreateInfo(
            sType=vk.VK_STRUCTURE_TYPE_RENDER_PASS_CREATE_INFO,
            attachmentCount=len(attachments), pAttachments=attachments, subpassCount=1,
            pSubpasses=[subpass], dependencyCount=1, pDependencies=[dependency]), None)
        free.append(lambda: vk.vkDestroyRenderPass(dev, render_pass, None))
        fb = vk.vkCreateFramebuffer(dev, vk.VkFramebufferCreateInfo(
            sType=vk.VK_STRUCTURE_TYPE_FRAMEBUFFER_CREATE_INFO, renderPass=render_pass,
            attachmentCount=len(targets), pAttachments=[v for _, _, v in targets],
            width=w, height=h, layers=1), None)
        free.append(lambda: vk.vkDestroyFramebuffer(dev, fb, None))
        if self._vertex is None:       # the pack's vertex program (target.toml [vertex])
            from shadergen.target import targets as declared
            self._vertex = _compile(declared()[TARGET].vertex_program[1], "vert", "main")
        vertex = self._module(self._vertex, free)
        stages = [vk.VkPipelineShaderStageCreateInfo(
            sType=vk.VK_STRUCTURE_TYPE_PIPELINE_SHADER_STAGE_CREATE_INFO,
            stage=vk.VK_SHADER_STAGE_VERTEX_BIT, module=vertex, pName="main"),
            vk.VkPipelineShaderStageCreateInfo(
            sType=vk.VK_STRUCTURE_TYPE_PIPELINE_SHADER_STAGE_CREATE_INFO,
            stage=vk.VK_SHADER_STAGE_FRAGMENT_BIT, module=module, pName=info["entry"])]
        blend = [vk.VkPipelineColorBlendAttachmentState(
            blendEnable=vk.VK_FALSE, colorWriteMask=0xF) for _ in targets]
        pipe = vk.vkCreateGraphicsPipelines(dev, None, 1, [vk.VkGraphicsPipelineCreateInfo(
            sType=vk.VK_STRUCTURE_TYPE_GRAPHICS_PIPELINE_CREATE_INFO, stageCount=2,
            pStages=stages,
            pVertexInputState=vk.VkPipelineVertexInputStateCreateInfo(
                sType=vk.VK_STRUCTURE_TYPE_PIPELINE_VERTEX_INPUT_STATE_CREATE_INFO),
            pInputAssemblyState=vk.VkPipelineInputAssemblyStateCreateInfo(
                sType=vk.VK_STRUCTURE_TYPE_PIPELINE_INPUT_ASSEMBLY_STATE_CREATE_INFO,
                topology=vk.VK_PRIMITIVE_TOPOLOGY_TRIANGLE_LIST),
            pViewportState=vk.VkPipelineViewportStateCreateInfo(
                sType=vk.VK_STRUCTURE_TYPE_PIPELINE_VIEWPORT_STATE_CREATE_INFO,
                viewportCount=1, pViewports=[vk.VkViewport(0, 0, w, h, 0.0, 1.0)],
                scissorCount=1, pScissors=[vk.VkRect2D(vk.VkOffset2D(0, 0),
                                                       vk.VkExtent2D(w, h))]),
            pRasterizationState=vk.VkPipelineRasterizationStateCreateInfo(
                sType=vk.VK_STRUCTURE_TYPE_PIPELINE_RASTERIZATION_STATE_CREATE_INFO,
                polygonMode=vk.VK_POLYGON_MODE_FILL, cullMode=vk.VK_CULL_MODE_NONE,
                frontFace=vk.VK_FRONT_FACE_COUNTER_CLOCKWISE, lineWidth=1.0),
            pMultisampleState=vk.VkPipelineMultisampleStateCreateInfo(
                sType=vk.VK_STRUCTURE_TYPE_PIPELINE_MULTISAMPLE_STATE_CREATE_INFO,
                rasterizationSamples=vk.VK_SAMPLE_COUNT_1_BIT),
            pColorBlendState=vk.VkPipelineColorBlendStateCreateInfo(
                sType=vk.VK_STRUCTURE_TYPE_PIPELINE_COLOR_BLEND_STATE_CREATE_INFO,
                attachmentCount=len(blend), pAttachments=blend),
            layout=layout, renderPass=render_pass, subpass=0)], None)[0]
        return pipe, render_pass, fb

    def filter_weights(self) -> np.ndarray:
        texels = np.array([[[0, 0, 0, 1], [1, 1, 1, 1]]], np.float32)
        out = self.run(RunRequest(_PROBE, "main", (PROBE_N, 1), {"t": texels},
                                  {"t": "linear"}, outputs=["o"], stage="frag"))
        return out["o"][0, :, 0]
